// The noise of a gauge channel (level, white floor, 1/f part, mains lines,
// zero drift and its uncertainty) from a quiet stretch, for `rig calibrate`.
#pragma once
#include <cstddef>
#include <vector>

namespace sensors {

struct NoiseEstimate {
  double sigma = 0.0;            // standard deviation after removing the linear drift (record units)
  double drift_per_second = 0.0; // slope of the linear fit (units / s)
  // Its standard error under the fitted white + 1/f noise (units / s): over a
  // quiet stretch of tens of seconds the 1/f part moves the slope far more
  // than white noise would, so a slope is a drift only when it is several
  // times this.
  double drift_se = 0.0;
  bool drift_significant() const { return drift_per_second * drift_per_second > 9.0 * drift_se * drift_se; }
  double white_floor = 0.0;      // one-sided PSD of the white part (units^2 / Hz)
  double pink_level = 0.0;       // C of the 1/f part, PSD = C / f (units^2)
  double white_share = 0.0, pink_share = 0.0, hum_share = 0.0;  // of sigma^2 (the emulator's model)
  double mains_hz = 0.0;         // 50 or 60 (0: no mains line found)
  int harmonics = 0;             // mains harmonics standing out of the floor
  double seconds = 0.0;          // length of the stretch analysed
};

// What the emulator's noise model fixes, so that the shares are the ones it
// would reproduce: its 1/f part spans pink_low_hz to rate/2 (flat below), and
// its white part's passband density integrates to the variance over
// white_bandwidth_hz (AntiAliasing::noise_bandwidth; 0: rate/2).
struct NoiseModelBasis {
  double pink_low_hz = 1e-3;
  double white_bandwidth_hz = 0.0;
};

// Noise of one channel over a quiet stretch, from its fitted white floor and
// 1/f level C.
NoiseEstimate estimate_noise(const std::vector<double>& x, double rate_hz, const NoiseModelBasis& basis);

// Standard deviation of the least-squares slope (units / s) of n samples at
// rate_hz in noise of one-sided density white + pink_level / max(f, f_low).
double slope_standard_error(std::size_t n, double rate_hz, double white, double pink_level, double f_low);

}  // namespace sensors
