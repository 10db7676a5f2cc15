// Estimates of the sensor and mount parameters from a record, for `rig
// calibrate`: the noise of a gauge channel (level, white floor, 1/f part,
// mains lines, zero drift) from a quiet stretch, and the ring-down of a load
// path's mount (frequency, damping) after a load change.
#pragma once
#include <cstddef>
#include <vector>

namespace sensors {

struct NoiseEstimate {
  double sigma = 0.0;            // standard deviation after removing the linear drift (record units)
  double drift_per_second = 0.0; // slope of the linear fit (units / s)
  double white_floor = 0.0;      // one-sided PSD of the white part (units^2 / Hz)
  double pink_level = 0.0;       // C of the 1/f part, PSD = C / f (units^2)
  double white_share = 0.0, pink_share = 0.0, hum_share = 0.0;  // of sigma^2 (the emulator's model)
  double mains_hz = 0.0;         // 50 or 60 (0: no mains line found)
  int harmonics = 0;             // mains harmonics standing out of the floor
  double seconds = 0.0;          // length of the stretch analysed
};

// Noise of one channel over a quiet stretch. The 1/f share is the one the
// emulator's model would have over a record of `record_seconds` (its 1/f
// noise spans 1/record to rate/2), from the fitted level C.
NoiseEstimate estimate_noise(const std::vector<double>& x, double rate_hz, double record_seconds);

struct RingDown {
  double frequency_hz = 0.0;   // undamped natural frequency
  double damping_ratio = 0.0;
  double amplitude = 0.0;      // first fitted envelope value (record units)
  bool found = false;
};

// A decaying oscillation in x[begin, end) (a load path just after a pour):
// the frequency of the largest spectral peak (zero-padded), and the damping
// from the decay of its envelope (analytic signal of the band around the
// peak) while it stands above `noise_sd`.
RingDown estimate_ring_down(const std::vector<double>& x, std::size_t begin, std::size_t end, double rate_hz, double noise_sd);

}  // namespace sensors
