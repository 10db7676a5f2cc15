#include "sensors/ring_down.hpp"

#include <fftw3.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>

namespace sensors {

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

struct Window {
  VectorXd y, t;
  // The fixed part of the model (level, slope, hum) and what a trial needs
  // of it: F, the factorised F^T F, (F^T F)^-1 F^T y and the residual without a ring.
  MatrixXd f;
  Eigen::LDLT<MatrixXd> ftf;
  VectorXd fixed_coef;
  double fixed_rss = 0.0;
};

// The linear part of one window's model for decay rate s and angular
// frequency w (w = 0: level, slope and hum only).
MatrixXd basis(const Window& win, double w, double s, double mains_hz, int harmonics) {
  const bool ring = w > 0.0;
  const long n = win.y.size(), p = 2 + (ring ? 2 : 0) + 2 * harmonics;
  MatrixXd phi(n, p);
  for (long i = 0; i < n; ++i) {
    const double t = win.t[i];
    long c = 0;
    phi(i, c++) = 1.0;
    phi(i, c++) = t;
    if (ring) {
      const double e = std::exp(-s * t);
      phi(i, c++) = e * std::cos(w * t);
      phi(i, c++) = e * std::sin(w * t);
    }
    for (int h = 1; h <= harmonics; ++h) {
      const double a = 2.0 * M_PI * h * mains_hz * t;
      phi(i, c++) = std::cos(a);
      phi(i, c++) = std::sin(a);
    }
  }
  return phi;
}

struct Solved {
  VectorXd coef;
  double rss = 0.0;
};

Solved solve(const MatrixXd& phi, const VectorXd& y) {
  Solved s;
  const MatrixXd g = phi.transpose() * phi;
  s.coef = g.ldlt().solve(phi.transpose() * y);
  s.rss = (y - phi * s.coef).squaredNorm();
  return s;
}

}  // namespace

FreeDecays locate_free_decays(const std::vector<double>& x, const std::vector<std::pair<std::size_t, std::size_t>>& ranges,
                              double rate, std::size_t quiet_end, double min_snr, double max_seconds) {
  FreeDecays out;
  const std::size_t n = x.size();
  if (n == 0) return out;
  // Centred moving averages by prefix sums.
  auto moving_average = [n](const std::vector<double>& v, std::size_t half) {
    std::vector<double> sum(n + 1, 0.0), m(n);
    for (std::size_t i = 0; i < n; ++i) sum[i + 1] = sum[i] + v[i];
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t a = i > half ? i - half : 0, b = std::min(n, i + half + 1);
      m[i] = (sum[b] - sum[a]) / static_cast<double>(b - a);
    }
    return m;
  };
  const std::size_t trend = std::max<std::size_t>(1, static_cast<std::size_t>(0.02 * rate));  // half of 40 ms
  const std::size_t rms = std::max<std::size_t>(1, static_cast<std::size_t>(0.0125 * rate));   // half of 25 ms
  const std::vector<double> level = moving_average(x, trend);
  std::vector<double> d2(n);
  for (std::size_t i = 0; i < n; ++i) d2[i] = (x[i] - level[i]) * (x[i] - level[i]);
  std::vector<double> env = moving_average(d2, rms);
  for (double& v : env) v = std::sqrt(v);
  {
    std::vector<double> quiet(env.begin(), env.begin() + static_cast<long>(std::min(quiet_end, n)));
    if (quiet.empty()) return out;
    std::nth_element(quiet.begin(), quiet.begin() + static_cast<long>(quiet.size() / 2), quiet.end());
    out.quiet_level = quiet[quiet.size() / 2];
  }
  if (!(out.quiet_level > 0.0)) return out;
  const std::size_t lag = 2 * rms;  // a rise: the envelope up by 30 % over 25 ms
  for (auto [a, b] : ranges) {
    b = std::min(b, n);
    std::vector<std::size_t> rises;  // to min_snr, in time order
    for (std::size_t i = a + lag; i + rms < b; ++i) {
      const bool peak = env[i] >= env[i - 1] && env[i] > env[i + 1] && env[i] >= 1.3 * env[i - lag];
      if (!peak) continue;
      const double snr = env[i] / out.quiet_level;
      out.best_snr = std::max(out.best_snr, snr);
      if (snr >= min_snr) rises.push_back(i);
    }
    // The last rise whose ring decays to twice the noise inside the range: a
    // range that ends as the next pour begins holds that pour's first
    // impacts, whose rings the range cuts off.
    for (std::size_t r = rises.size(); r-- > 0;) {
      const std::size_t start = rises[r];
      const std::size_t limit = start + static_cast<std::size_t>(max_seconds * rate), cap = std::min(b, limit);
      std::size_t end = start + 1;
      while (end < cap && env[end] > 2.0 * out.quiet_level) ++end;
      const bool cut_by_range = end >= b && limit > b;
      if (cut_by_range && r > 0) continue;
      end = std::min(cap, end + 2 * rms);  // the envelope lags the ring by its smoothing
      if (end < start + 64) break;
      out.windows.emplace_back(start, end);
      out.snr.push_back(env[start] / out.quiet_level);
      break;
    }
  }
  return out;
}

void start_after_last_impact(const std::vector<double>& x, FreeDecays& fd, double rate, std::size_t quiet_end, double min_snr,
                             double mains_hz, int harmonics) {
  // The record's noise variance about a line, from the quiet stretch.
  const std::size_t nq = std::min(quiet_end, x.size());
  if (nq < 16) return;
  double mean = 0.0;
  for (std::size_t i = 0; i < nq; ++i) mean += x[i] / nq;
  double var = 0.0;
  for (std::size_t i = 0; i < nq; ++i) var += (x[i] - mean) * (x[i] - mean) / (nq - 1);
  const std::size_t step = std::max<std::size_t>(1, static_cast<std::size_t>(0.005 * rate));
  fd.fit_ratio.assign(fd.windows.size(), std::numeric_limits<double>::infinity());
  for (std::size_t k = 0; k < fd.windows.size(); ++k) {
    auto& [a, b] = fd.windows[k];
    // Later starts while the fitted ring still stands min_snr over the noise.
    struct Start {
      std::size_t at;
      double ratio, hz, hz_se;
    };
    std::vector<Start> starts;
    for (std::size_t t = a; t + 64 < b; t += step) {
      const RingDownFit f = fit_ring_down(x, {{t, b}}, rate, mains_hz, harmonics);
      if (!(f.noise_sd > 0.0) || f.amplitudes.empty()) break;
      if (f.amplitudes[0] < min_snr * std::sqrt(var)) break;
      starts.push_back({t, f.noise_sd * f.noise_sd / var, f.frequency_hz, f.frequency_se});
    }
    // The first start that fits to the noise and whose frequency a start one
    // ring period later confirms (within 2 of the later one's standard
    // errors): a few impacts left in a window barely raise its residual, but
    // they pull its frequency; else the best fitting start.
    std::size_t best = a;
    double best_ratio = std::numeric_limits<double>::infinity();
    for (const Start& s : starts)
      if (s.ratio < best_ratio) { best_ratio = s.ratio; best = s.at; }
    for (std::size_t q = 0; q < starts.size(); ++q) {
      const Start& s = starts[q];
      if (!(s.ratio < 1.2)) continue;
      const std::size_t period = static_cast<std::size_t>(rate / std::max(1.0, s.hz));
      std::size_t later = q + 1;
      while (later < starts.size() && starts[later].at < s.at + period) ++later;
      if (later < starts.size() && std::fabs(starts[later].hz - s.hz) > 2.0 * starts[later].hz_se) continue;
      best = s.at;
      best_ratio = s.ratio;
      break;
    }
    a = best;
    fd.fit_ratio[k] = best_ratio;
  }
}

namespace {

// The record's samples in each range of at least 64, with their times from
// the range's start. Built in place, in room reserved before: a Window is
// never moved, since moving an LDLT not yet computed reads its unset status.
std::vector<Window> windows_of(const std::vector<double>& x, const std::vector<std::pair<std::size_t, std::size_t>>& ranges,
                               double rate) {
  std::vector<Window> wins;
  wins.reserve(ranges.size());
  for (auto [a, b] : ranges) {
    b = std::min(b, x.size());
    if (b < a + 64) continue;
    Window& w = wins.emplace_back();
    w.y.resize(static_cast<long>(b - a));
    w.t.resize(static_cast<long>(b - a));
    for (std::size_t i = a; i < b; ++i) {
      w.y[static_cast<long>(i - a)] = x[i];
      w.t[static_cast<long>(i - a)] = static_cast<double>(i - a) / rate;
    }
  }
  return wins;
}

// Starting frequencies: the three strongest local peaks (a weak ring can lose
// the first place to a noise peak) of the windows' summed spectra, after
// their level, slope and hum are taken out; (power, Hz).
std::vector<std::pair<double, double>> spectral_peaks(const std::vector<Window>& wins, double rate, double mains_hz, int harmonics) {
  long longest = 0;
  for (const Window& w : wins) longest = std::max<long>(longest, w.y.size());
  std::size_t nfft = 1;
  while (nfft < 8 * static_cast<std::size_t>(longest)) nfft *= 2;
  const std::size_t nf = nfft / 2 + 1;
  std::vector<double> power(nf, 0.0), in(nfft);
  fftw_complex* spec = fftw_alloc_complex(nf);
  fftw_plan plan = fftw_plan_dft_r2c_1d(static_cast<int>(nfft), in.data(), spec, FFTW_ESTIMATE);
  for (const Window& w : wins) {
    const MatrixXd phi = basis(w, 0.0, 0.0, mains_hz, harmonics);
    const VectorXd r = w.y - phi * solve(phi, w.y).coef;
    std::fill(in.begin(), in.end(), 0.0);
    for (long i = 0; i < r.size(); ++i) in[static_cast<std::size_t>(i)] = r[i];
    fftw_execute(plan);
    for (std::size_t k = 0; k < nf; ++k) power[k] += spec[k][0] * spec[k][0] + spec[k][1] * spec[k][1];
  }
  fftw_destroy_plan(plan);
  fftw_free(spec);
  std::vector<std::pair<double, double>> peaks;
  for (std::size_t k = 1; k + 1 < nf; ++k) {
    const double f = k * rate / nfft;
    if (f < 2.0 || f > 0.45 * rate || power[k] < power[k - 1] || power[k] < power[k + 1]) continue;
    bool near_mains = false;
    for (int h = 1; h <= harmonics; ++h) near_mains |= std::fabs(f - h * mains_hz) < 3.0;
    if (!near_mains) peaks.emplace_back(power[k], f);
  }
  std::sort(peaks.rbegin(), peaks.rend());
  peaks.resize(std::min<std::size_t>(3, peaks.size()));
  return peaks;
}

// The residual with a ring of (w, s), by the ring columns R projected off the
// fixed part: rss = fixed_rss - u^T Q^-1 u, Q = R^T (I - P_F) R,
// u = R^T (y - F fixed_coef). R by a complex recurrence, no trigonometry per sample.
double total_rss(const std::vector<Window>& wins, double w, double s, double rate) {
  double rss = 0.0;
  MatrixXd r;
  for (const Window& win : wins) {
    const long n = win.y.size();
    r.resize(n, 2);
    const std::complex<double> step = std::exp(std::complex<double>(-s, w) / rate);
    std::complex<double> z = 1.0;
    for (long i = 0; i < n; ++i, z *= step) { r(i, 0) = z.real(); r(i, 1) = z.imag(); }
    const MatrixXd fr = win.f.transpose() * r;
    const Eigen::Matrix2d q = r.transpose() * r - fr.transpose() * win.ftf.solve(fr);
    const Eigen::Vector2d u = r.transpose() * (win.y - win.f * win.fixed_coef);
    rss += win.fixed_rss - u.dot(q.ldlt().solve(u));
  }
  return rss;
}

// From each candidate: the decay rate on a logarithmic grid of damping
// ratios, then a pattern search in (w, ln s); the best of them.
struct Ring {
  double w = 0.0, s = 0.0, rss = std::numeric_limits<double>::infinity();
};
Ring search_ring(const std::vector<Window>& wins, const std::vector<std::pair<double, double>>& peaks, double rate) {
  Ring best;
  for (const auto& [p, f0] : peaks) {
    double cw = 2.0 * M_PI * f0, cs = 0.0, crss = std::numeric_limits<double>::infinity();
    for (double zeta = 0.002; zeta < 0.7; zeta *= 1.25) {
      const double r = total_rss(wins, cw, zeta * cw, rate);
      if (r < crss) { crss = r; cs = zeta * cw; }
    }
    double hw = 0.01 * cw, hs = 0.2;
    for (int it = 0; it < 400 && (hw > 1e-7 * cw || hs > 1e-6); ++it) {
      bool moved = false;
      for (const auto& [dw, dls] : {std::pair{hw, 0.0}, {-hw, 0.0}, {0.0, hs}, {0.0, -hs}}) {
        const double tw = cw + dw, ts = cs * std::exp(dls);
        if (tw <= 0.0) continue;
        const double r = total_rss(wins, tw, ts, rate);
        if (r < crss) { crss = r; cw = tw; cs = ts; moved = true; break; }
      }
      if (!moved) { hw *= 0.5; hs *= 0.5; }
    }
    if (crss < best.rss) best = {cw, cs, crss};
  }
  return best;
}

// The covariance of (w, s): the curvature of the residual with each window's
// linear terms projected out (variable projection). The residual is not white
// (1/f noise, the filter's shaping, what the bed still did), so it is the
// sandwich M^-1 B M^-1 with B from the residual's autocovariance over one
// ring period (Newey-West, Bartlett weights), never below the white-noise
// bound. Also each window's ring amplitude and the residual variance.
Eigen::Matrix2d ring_covariance(const std::vector<Window>& wins, const Ring& ring, double rate, double mains_hz, int harmonics,
                                RingDownFit& fit, double& s2) {
  const double w = ring.w, s = ring.s;
  Eigen::Matrix2d m = Eigen::Matrix2d::Zero();
  long samples = 0, params = 2;
  std::vector<MatrixXd> rows;    // per window, the projected Jacobian
  std::vector<VectorXd> resid;   // per window, the residual
  for (const Window& win : wins) {
    const MatrixXd phi = basis(win, w, s, mains_hz, harmonics);
    const Solved sol = solve(phi, win.y);
    const double a = sol.coef[2], b = sol.coef[3];
    fit.amplitudes.push_back(std::hypot(a, b));
    const long n = win.y.size();
    MatrixXd j(n, 2);
    for (long i = 0; i < n; ++i) {
      const double t = win.t[i], e = std::exp(-s * t), c = std::cos(w * t), sn = std::sin(w * t);
      j(i, 0) = t * e * (-a * sn + b * c);
      j(i, 1) = -t * e * (a * c + b * sn);
    }
    const MatrixXd g = phi.transpose() * phi;
    const MatrixXd r = j - phi * g.ldlt().solve(phi.transpose() * j);
    m += r.transpose() * r;
    rows.push_back(r);
    resid.push_back(win.y - phi * sol.coef);
    samples += n;
    params += phi.cols();
  }
  s2 = ring.rss / static_cast<double>(std::max<long>(1, samples - params));
  const long lags = std::max<long>(1, std::lround(rate / std::max(1.0, w / (2.0 * M_PI))));
  std::vector<double> autocov(static_cast<std::size_t>(lags + 1), 0.0);
  for (const VectorXd& e : resid)
    for (long k = 0; k <= lags; ++k)
      for (long i = 0; i + k < e.size(); ++i) autocov[static_cast<std::size_t>(k)] += e[i] * e[i + k];
  for (double& c : autocov) c /= static_cast<double>(std::max<long>(1, samples - params));
  Eigen::Matrix2d bread = Eigen::Matrix2d::Zero();
  for (const MatrixXd& r : rows)
    for (long k = 0; k <= lags; ++k) {
      const double weight = (k == 0 ? 1.0 : 1.0 - static_cast<double>(k) / (lags + 1)) * autocov[static_cast<std::size_t>(k)];
      if (k >= r.rows()) break;
      const long n = r.rows() - k;
      const Eigen::Matrix2d cross = r.topRows(n).transpose() * r.bottomRows(n);
      if (k == 0) bread += weight * cross;
      else bread += weight * (cross + cross.transpose());
    }
  const Eigen::Matrix2d minv = m.inverse();
  Eigen::Matrix2d cov = minv * bread * minv;
  if (!(cov(0, 0) >= s2 * minv(0, 0)) || !(cov(1, 1) >= s2 * minv(1, 1))) cov = s2 * minv;
  return cov;
}

}  // namespace

RingDownFit fit_ring_down(const std::vector<double>& x, const std::vector<std::pair<std::size_t, std::size_t>>& ranges,
                          double rate, double mains_hz, int harmonics) {
  RingDownFit fit;
  if (!(mains_hz > 0.0)) harmonics = 0;
  harmonics = std::max(0, harmonics);
  std::vector<Window> wins = windows_of(x, ranges, rate);
  if (wins.empty()) return fit;
  const auto peaks = spectral_peaks(wins, rate, mains_hz, harmonics);
  if (peaks.empty()) return fit;
  for (Window& win : wins) {
    win.f = basis(win, 0.0, 0.0, mains_hz, harmonics);
    win.ftf.compute(win.f.transpose() * win.f);
    win.fixed_coef = win.ftf.solve(win.f.transpose() * win.y);
    win.fixed_rss = (win.y - win.f * win.fixed_coef).squaredNorm();
  }
  const Ring ring = search_ring(wins, peaks, rate);
  double s2 = 0.0;
  const Eigen::Matrix2d cov = ring_covariance(wins, ring, rate, mains_hz, harmonics, fit, s2);
  const double w = ring.w, s = ring.s, wn = std::hypot(w, s);
  fit.frequency_hz = wn / (2.0 * M_PI);
  fit.damping_ratio = s / wn;
  fit.noise_sd = std::sqrt(s2);
  // d(f_n, zeta) / d(w, s).
  Eigen::Matrix2d jac;
  jac << w / (2.0 * M_PI * wn), s / (2.0 * M_PI * wn), -s * w / (wn * wn * wn), w * w / (wn * wn * wn);
  const Eigen::Matrix2d c = jac * cov * jac.transpose();
  fit.frequency_se = std::sqrt(std::max(0.0, c(0, 0)));
  fit.damping_se = std::sqrt(std::max(0.0, c(1, 1)));
  fit.found = std::isfinite(fit.frequency_se) && std::isfinite(fit.damping_se) && s > 0.0 &&
              fit.frequency_se < 0.5 * fit.frequency_hz && fit.damping_se < 0.5 * fit.damping_ratio;
  return fit;
}

double one_sigma_student(int dof) {
  if (dof <= 0) return std::numeric_limits<double>::infinity();
  if (dof == 1) return 1.8373;
  if (dof == 2) return 1.3213;
  // Cornish-Fisher series about z = 1, within 2e-4 from three degrees of freedom.
  const double n = dof;
  return 1.0 + 0.5 / n + 0.25 / (n * n) + 0.0625 / (n * n * n);
}

FreeDecays undisturbed(const FreeDecays& fd, double max_fit_ratio) {
  FreeDecays kept;
  kept.quiet_level = fd.quiet_level;
  kept.best_snr = fd.best_snr;
  for (std::size_t k = 0; k < fd.windows.size(); ++k)
    if (k < fd.fit_ratio.size() && fd.fit_ratio[k] < max_fit_ratio) {
      kept.windows.push_back(fd.windows[k]);
      kept.snr.push_back(fd.snr[k]);
      kept.fit_ratio.push_back(fd.fit_ratio[k]);
    }
  return kept;
}

RingDownFit fit_free_decays(const std::vector<double>& x, const FreeDecays& fd, double rate, double mains_hz, int harmonics) {
  if (fd.windows.size() < 2) return RingDownFit{};
  RingDownFit fit = fit_ring_down(x, fd.windows, rate, mains_hz, harmonics);
  if (!fit.found) return fit;
  double cf = 0.0, cz = 0.0;
  int used = 0;
  for (const auto& w : fd.windows) {
    const RingDownFit one = fit_ring_down(x, {w}, rate, mains_hz, harmonics);
    if (!(one.frequency_se > 0.0) || !(one.damping_se > 0.0)) continue;
    cf += std::pow((one.frequency_hz - fit.frequency_hz) / one.frequency_se, 2);
    cz += std::pow((one.damping_ratio - fit.damping_ratio) / one.damping_se, 2);
    ++used;
  }
  if (used >= 2) {
    fit.scatter_dof = used - 1;
    fit.student_factor = one_sigma_student(fit.scatter_dof);
    fit.frequency_widening = std::sqrt(std::max(1.0, cf / (used - 1)));
    fit.damping_widening = std::sqrt(std::max(1.0, cz / (used - 1)));
  }
  if (fit.frequency_widening > 1.0) fit.frequency_se *= fit.frequency_widening * fit.student_factor;
  if (fit.damping_widening > 1.0) fit.damping_se *= fit.damping_widening * fit.student_factor;
  fit.found = fit.frequency_se < 0.5 * fit.frequency_hz && fit.damping_se < 0.5 * fit.damping_ratio;
  return fit;
}

}  // namespace sensors
