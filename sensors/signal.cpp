#include "sensors/signal.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <stdexcept>

#include <fftw3.h>

namespace sensors {

namespace {
// Modified Bessel function I0 by its power series (converges fast for the
// arguments of Kaiser windows).
double bessel_i0(double x) {
  double sum = 1.0, term = 1.0;
  for (int k = 1; k < 200; ++k) {
    term *= (x / (2.0 * k)) * (x / (2.0 * k));
    sum += term;
    if (term < 1e-17 * sum) break;
  }
  return sum;
}
}  // namespace

std::vector<double> kaiser_lowpass(double rate, double pass, double stop, double att) {
  if (!(pass > 0 && stop > pass && stop < rate / 2)) throw std::invalid_argument("kaiser_lowpass: need 0 < pass < stop < rate/2");
  const double dw = 2.0 * M_PI * (stop - pass) / rate;
  int n = static_cast<int>(std::ceil((att - 7.95) / (2.285 * dw))) + 1;
  if (n % 2 == 0) ++n;
  const double beta = att > 50 ? 0.1102 * (att - 8.7) : att > 21 ? 0.5842 * std::pow(att - 21, 0.4) + 0.07886 * (att - 21) : 0.0;
  const double fc = 0.5 * (pass + stop) / rate;  // cycles per sample
  const int m = (n - 1) / 2;
  std::vector<double> h(n);
  double sum = 0.0;
  for (int k = 0; k < n; ++k) {
    const int t = k - m;
    const double sinc = t == 0 ? 2.0 * fc : std::sin(2.0 * M_PI * fc * t) / (M_PI * t);
    const double r = static_cast<double>(t) / m;
    h[k] = sinc * bessel_i0(beta * std::sqrt(std::max(0.0, 1.0 - r * r))) / bessel_i0(beta);
    sum += h[k];
  }
  for (double& v : h) v /= sum;  // unit DC gain
  return h;
}

double fir_gain(const std::vector<double>& h, double rate, double f) {
  std::complex<double> s = 0.0;
  for (std::size_t k = 0; k < h.size(); ++k) s += h[k] * std::polar(1.0, -2.0 * M_PI * f / rate * static_cast<double>(k));
  return std::abs(s);
}

PinkNoise::PinkNoise(Xoshiro256& rng, double rate, double f_low, double sigma) {
  const double nyquist = 0.5 * rate;
  if (!(sigma > 0.0) || !(f_low > 0.0) || !(f_low < nyquist)) return;
  // Corners f_low * r^(k + 1/2), r = 10^(1/3): each section's Lorentzian
  // (variance v, corner fc) has density 2 v / (pi fc) / (1 + (f / fc)^2); a
  // log-uniform set of them sums to v / (f ln r), so v = sigma^2 ln r / ln(nyquist / f_low).
  const double ratio = std::pow(10.0, 1.0 / 3.0);
  const double span = std::log(nyquist / f_low);
  const int sections = std::max(1, static_cast<int>(std::ceil(span / std::log(ratio))));
  std::vector<double> corner(sections), v(sections, sigma * sigma * std::log(ratio) / span);
  for (int k = 0; k < sections; ++k) {
    corner[k] = std::min(nyquist, f_low * std::pow(ratio, k + 0.5));
    decay_.push_back(std::exp(-2.0 * M_PI * f_low * std::pow(ratio, k + 0.5) / rate));
  }
  // Sampled sections miss 1/f at the band's ends (aliasing near Nyquist, the
  // missing sections below f_low): the variances are corrected, a few
  // multiplicative sweeps, until the sampled density is sigma^2 / (f ln(nyquist / f_low))
  // at every corner; then it is within about 1 dB of it from 2 f_low to Nyquist.
  auto density = [&](double f) {
    const double c = std::cos(2.0 * M_PI * f / rate);
    double d = 0.0;
    for (int k = 0; k < sections; ++k) {
      const double a = decay_[k];
      d += v[k] * (1.0 - a * a) / (1.0 - 2.0 * a * c + a * a) * 2.0 / rate;
    }
    return d;
  };
  for (int sweep = 0; sweep < 30; ++sweep)
    for (int k = 0; k < sections; ++k) v[k] = std::max(0.0, v[k] * sigma * sigma / (corner[k] * span) / density(corner[k]));
  for (int k = 0; k < sections; ++k) {
    const double a = decay_[k];
    drive_.push_back(std::sqrt(v[k] * (1.0 - a * a)));
    state_.push_back(std::sqrt(v[k]) * rng.normal());  // the stationary distribution
  }
}

Spectrum welch_psd(const std::vector<double>& x, double rate, std::size_t seg) {
  Spectrum s;
  if (seg < 8 || x.size() < seg) return s;
  const std::size_t nf = seg / 2 + 1, hop = seg / 2;
  std::vector<double> win(seg);
  double wsum2 = 0.0;
  for (std::size_t i = 0; i < seg; ++i) {
    win[i] = 0.5 - 0.5 * std::cos(2.0 * M_PI * i / seg);
    wsum2 += win[i] * win[i];
  }
  double* in = fftw_alloc_real(seg);
  fftw_complex* out = fftw_alloc_complex(nf);
  fftw_plan plan = fftw_plan_dft_r2c_1d(static_cast<int>(seg), in, out, FFTW_ESTIMATE);
  s.density.assign(nf, 0.0);
  std::size_t count = 0;
  for (std::size_t start = 0; start + seg <= x.size(); start += hop, ++count) {
    const double m = mean(x, start, start + seg);
    for (std::size_t i = 0; i < seg; ++i) in[i] = (x[start + i] - m) * win[i];
    fftw_execute(plan);
    for (std::size_t k = 0; k < nf; ++k) s.density[k] += out[k][0] * out[k][0] + out[k][1] * out[k][1];
  }
  fftw_destroy_plan(plan);
  fftw_free(in);
  fftw_free(out);
  s.frequency.resize(nf);
  for (std::size_t k = 0; k < nf; ++k) {
    s.frequency[k] = k * rate / seg;
    const double one_sided = (k == 0 || (k == nf - 1 && seg % 2 == 0)) ? 1.0 : 2.0;
    s.density[k] *= one_sided / (rate * wsum2 * count);
  }
  return s;
}

double log_log_slope(const Spectrum& s, double f0, double f1) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int n = 0;
  for (std::size_t k = 1; k < s.frequency.size(); ++k) {
    if (s.frequency[k] < f0 || s.frequency[k] > f1 || s.density[k] <= 0) continue;
    const double lx = std::log10(s.frequency[k]), ly = std::log10(s.density[k]);
    sx += lx; sy += ly; sxx += lx * lx; sxy += lx * ly;
    ++n;
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

double mean(const std::vector<double>& x, std::size_t b, std::size_t e) {
  e = std::min(e, x.size());
  double s = 0.0;
  for (std::size_t i = b; i < e; ++i) s += x[i];
  return e > b ? s / static_cast<double>(e - b) : 0.0;
}

double standard_deviation(const std::vector<double>& x, std::size_t b, std::size_t e) {
  e = std::min(e, x.size());
  const double m = mean(x, b, e);
  double s = 0.0;
  for (std::size_t i = b; i < e; ++i) s += (x[i] - m) * (x[i] - m);
  return e > b + 1 ? std::sqrt(s / static_cast<double>(e - b - 1)) : 0.0;
}

}  // namespace sensors
