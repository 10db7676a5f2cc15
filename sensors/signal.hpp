// Signal processing for the acquisition chain: the anti-aliasing FIR filter
// design, coloured-noise synthesis by spectral shaping (FFTW) and the
// Welch power spectral density used to check and to calibrate noise.
#pragma once
#include <cstddef>
#include <vector>

#include "sensors/random.hpp"

namespace sensors {

// Linear-phase low-pass FIR by the Kaiser window method: gain 1 +- ripple up to
// `passband_hz`, at most -attenuation_db from `stopband_hz` on, at sample rate
// `rate_hz`. Odd length, so the delay is (taps - 1) / 2 samples.
std::vector<double> kaiser_lowpass(double rate_hz, double passband_hz, double stopband_hz, double attenuation_db);
// |H(f)| of an FIR filter.
double fir_gain(const std::vector<double>& taps, double rate_hz, double f_hz);

// Gaussian noise with a 1/f^alpha spectrum between f_low and rate/2, zero
// mean and standard deviation `sigma` over the record (FFTW_ESTIMATE plans,
// so the output depends only on the generator state).
std::vector<double> coloured_noise(Xoshiro256& rng, std::size_t n, double rate_hz, double alpha, double f_low,
                                   double sigma);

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
