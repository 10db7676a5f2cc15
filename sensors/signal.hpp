// Signal processing for the acquisition chain: the anti-aliasing FIR filter
// design, 1/f noise made sample by sample, and the Welch power spectral
// density (FFTW) used to check and to calibrate noise.
#pragma once
#include <cstddef>
#include <vector>

#include "common/random.hpp"

namespace sensors {

using common::Xoshiro256;

// Linear-phase low-pass FIR by the Kaiser window method: gain 1 +- ripple up to
// `passband_hz`, at most -attenuation_db from `stopband_hz` on, at sample rate
// `rate_hz`. Odd length, so the delay is (taps - 1) / 2 samples.
std::vector<double> kaiser_lowpass(double rate_hz, double passband_hz, double stopband_hz, double attenuation_db);
// |H(f)| of an FIR filter.
double fir_gain(const std::vector<double>& taps, double rate_hz, double f_hz);

// 1/f noise made sample by sample, for a record of any length: a sum of
// first-order (Ornstein-Uhlenbeck) processes with corners three per decade
// from f_low to rate/2, whose variances are set so that the sum has a 1/f
// density within about 1 dB over that band (flat below f_low). Each section starts
// in its stationary state, so the record has no start-up transient, and a
// record made in pieces is the same as one made whole. The level is set so
// that the 1/f density integrates to sigma^2 over [f_low, rate/2].
class PinkNoise {
 public:
  PinkNoise() = default;
  PinkNoise(Xoshiro256& rng, double rate_hz, double f_low, double sigma);
  double next(Xoshiro256& rng) {
    double sum = 0.0;
    for (std::size_t k = 0; k < state_.size(); ++k) {
      state_[k] = decay_[k] * state_[k] + drive_[k] * rng.normal();
      sum += state_[k];
    }
    return sum;
  }
  std::size_t sections() const { return state_.size(); }

 private:
  std::vector<double> decay_, drive_, state_;
};

// One-sided PSD estimate (units^2/Hz), Hann window, 50% overlap.
struct Spectrum {
  std::vector<double> frequency, density;
};
Spectrum welch_psd(const std::vector<double>& x, double rate_hz, std::size_t segment);

// Least-squares slope of log10(density) against log10(frequency) in [f0, f1].
double log_log_slope(const Spectrum& s, double f0, double f1);

double mean(const std::vector<double>& x, std::size_t begin = 0, std::size_t end = static_cast<std::size_t>(-1));
double standard_deviation(const std::vector<double>& x, std::size_t begin = 0,
                          std::size_t end = static_cast<std::size_t>(-1));

}  // namespace sensors
