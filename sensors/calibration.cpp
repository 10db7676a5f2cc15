#include "sensors/calibration.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>

#include "sensors/signal.hpp"

namespace sensors {

namespace {

// Mean of the density over [f0, f1], skipping bins within `guard` Hz of mains lines.
double band_mean(const Spectrum& s, double f0, double f1, double mains, double guard) {
  double sum = 0.0;
  int n = 0;
  for (std::size_t k = 1; k < s.frequency.size(); ++k) {
    const double f = s.frequency[k];
    if (f < f0 || f > f1) continue;
    if (mains > 0.0) {
      const double m = std::fmod(f, mains);
      if (std::min(m, mains - m) < guard) continue;
    }
    sum += s.density[k];
    ++n;
  }
  return n ? sum / n : 0.0;
}

}  // namespace

double slope_standard_error(std::size_t n, double rate, double white, double pink, double f_low) {
  if (n < 3) return std::numeric_limits<double>::infinity();
  // The slope is sum_i w_i x_i with w_i = rate (i - m) / Q, Q = n (n^2 - 1) / 12;
  // its variance is the integral of the density times |W(f)|^2, where
  // sum_i (i - m) e^{-j theta i} has the magnitude of D'(theta), D the
  // Dirichlet kernel sin(n theta / 2) / sin(theta / 2).
  const double nd = static_cast<double>(n), q = nd * (nd * nd - 1.0) / 12.0;
  const double df = rate / (16.0 * nd), nyq = 0.5 * rate;
  double var = 0.0;
  for (double f = 0.5 * df; f < nyq; f += df) {
    const double th = 2.0 * M_PI * f / rate, s = std::sin(0.5 * th), c = std::cos(0.5 * th);
    const double d = nd * th < 1e-3 ? -th * q : (0.5 * nd * std::cos(0.5 * nd * th) * s - 0.5 * std::sin(0.5 * nd * th) * c) / (s * s);
    const double w = rate * d / q;
    var += (white + pink / std::max(f, f_low)) * w * w * df;
  }
  return std::sqrt(var);
}

namespace {

// The linear drift by least squares (its slope, per second) and the residual.
std::vector<double> remove_drift(const std::vector<double>& x, double rate, double& slope) {
  const std::size_t n = x.size();
  double st = 0, sx = 0, stt = 0, stx = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double t = i / rate;
    st += t; sx += x[i]; stt += t * t; stx += t * x[i];
  }
  slope = (n * stx - st * sx) / (n * stt - st * st);
  const double icpt = (sx - slope * st) / n;
  std::vector<double> r(n);
  for (std::size_t i = 0; i < n; ++i) r[i] = x[i] - icpt - slope * (i / rate);
  return r;
}

// Mains: a line at 50 or 60 Hz well above its neighbourhood, and how many of
// its harmonics stand out too.
void find_mains(const Spectrum& s, double df, double nyq, NoiseEstimate& e) {
  auto peak_ratio = [&](double f) {
    const std::size_t k = static_cast<std::size_t>(std::llround(f / df));
    if (k + 8 >= s.density.size() || k < 8) return 0.0;
    double peak = 0.0;
    for (std::size_t q = k - 2; q <= k + 2; ++q) peak = std::max(peak, s.density[q]);
    double around = 0.0;
    for (std::size_t q = k - 8; q <= k + 8; ++q)
      if (q + 4 < k || q > k + 4) around += s.density[q];
    return peak / (around / 10.0);
  };
  for (double f0 : {50.0, 60.0}) {
    if (peak_ratio(f0) > 20.0) {
      e.mains_hz = f0;
      for (int h = 1; h <= 10 && h * f0 < nyq - 5 * df; ++h)
        if (peak_ratio(h * f0) > 5.0) e.harmonics = h;
      return;
    }
  }
}

// The 1/f level C from (PSD - floor) f over the low band, away from the mains lines.
double pink_level(const Spectrum& s, double df, double guard, const NoiseEstimate& e) {
  double c = 0.0;
  int m = 0;
  for (std::size_t k = 1; k < s.frequency.size(); ++k) {
    const double f = s.frequency[k];
    if (f < std::max(4.0 * df, 1.0) || f > 30.0) continue;
    if (e.mains_hz > 0.0) {
      const double q = std::fmod(f, e.mains_hz);
      if (std::min(q, e.mains_hz - q) < guard) continue;
    }
    c += (s.density[k] - e.white_floor) * f;
    ++m;
  }
  return m ? std::max(0.0, c / m) : 0.0;
}

// Hum: the mains lines' power above the white and 1/f floor.
double hum_power(const Spectrum& s, double df, const NoiseEstimate& e) {
  double hum = 0.0;
  if (e.mains_hz <= 0.0) return hum;
  for (int h = 1; h <= e.harmonics; ++h) {
    const std::size_t k = static_cast<std::size_t>(std::llround(h * e.mains_hz / df));
    for (std::size_t q = k - 4; q <= k + 4 && q < s.density.size(); ++q) {
      const double f = s.frequency[q];
      hum += std::max(0.0, s.density[q] - e.white_floor - e.pink_level / f) * df;
    }
  }
  return hum;
}

}  // namespace

NoiseEstimate estimate_noise(const std::vector<double>& x, double rate, const NoiseModelBasis& basis) {
  NoiseEstimate e;
  const std::size_t n = x.size();
  e.seconds = n / rate;
  if (n < 64) return e;
  double slope = 0.0;
  const std::vector<double> r = remove_drift(x, rate, slope);
  e.drift_per_second = slope;
  e.sigma = standard_deviation(r);
  // Welch PSD with about 0.25 Hz bins where the stretch allows (at least 8 segments).
  std::size_t seg = 1;
  while (seg * 2 <= std::min<std::size_t>(n / 4, static_cast<std::size_t>(4.0 * rate))) seg *= 2;
  const Spectrum s = welch_psd(r, rate, seg);
  const double df = rate / seg, nyq = 0.5 * rate;
  find_mains(s, df, nyq, e);
  const double guard = 4.0 * df;
  // White floor: the top of the band (the 1/f part is negligible there).
  e.white_floor = band_mean(s, 0.5 * nyq, 0.9 * nyq, e.mains_hz, guard);
  e.pink_level = pink_level(s, df, guard, e);
  const double hum = hum_power(s, df, e);
  // The emulator sets its 1/f level so that C / f integrates to the pink
  // variance over [f_low, nyq]: C ln(nyq / f_low).
  const double f_low = basis.pink_low_hz;
  const double bandwidth = basis.white_bandwidth_hz > 0.0 ? basis.white_bandwidth_hz : nyq;
  const double white = e.white_floor * bandwidth, pink = e.pink_level * std::log(nyq / f_low);
  e.drift_se = slope_standard_error(n, rate, e.white_floor, e.pink_level, f_low);
  const double total = white + pink + hum;
  if (total > 0.0) {
    e.white_share = white / total;
    e.pink_share = pink / total;
    e.hum_share = hum / total;
  }
  return e;
}

}  // namespace sensors
