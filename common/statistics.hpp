// The few distributions the tools' statistics need: the normal, Student's t
// and chi-square quantiles, and the realizations needed to resolve an effect.
// The t and chi-square quantiles are exact to about 1e-8 (continued
// fractions for the incomplete beta and gamma functions, then bisection),
// since campaigns have 2-10 degrees of freedom, where series shortcuts err.
#pragma once
#include <algorithm>
#include <cmath>
#include <functional>

namespace common {

// Inverse of the standard normal distribution function (Acklam's rational
// approximation, relative error below 1.2e-9).
inline double normal_quantile(double p) {
  static const double a[] = {-3.969683028665376e+01, 2.209460984245205e+02, -2.759285104469687e+02,
                             1.383577518672690e+02, -3.066479806614716e+01, 2.506628277459239e+00};
  static const double b[] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                             6.680131188771972e+01, -1.328068155288572e+01};
  static const double c[] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                             -2.549671348583410e+00, 4.374664141464968e+00, 2.938163982698783e+00};
  static const double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00, 3.754408661907416e+00};
  const double lo = 0.02425;
  if (p < lo) {
    const double q = std::sqrt(-2 * std::log(p));
    return (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) / ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
  }
  if (p > 1 - lo) return -normal_quantile(1 - p);
  const double q = p - 0.5, r = q * q;
  return (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
         (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1);
}

namespace detail {

constexpr double kTiny = 1e-300;

// The continued fraction of the regularized incomplete beta function (modified Lentz).
inline double beta_fraction(double a, double b, double x) {
  const double qab = a + b, qap = a + 1, qam = a - 1;
  double c = 1, d = 1 - qab * x / qap;
  d = 1 / (std::fabs(d) < kTiny ? kTiny : d);
  double h = d;
  for (int m = 1; m <= 400; ++m) {
    const double m2 = 2.0 * m;
    double aa = m * (b - m) * x / ((qam + m2) * (a + m2));
    d = 1 + aa * d;
    c = 1 + aa / c;
    d = 1 / (std::fabs(d) < kTiny ? kTiny : d);
    c = std::fabs(c) < kTiny ? kTiny : c;
    h *= d * c;
    aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
    d = 1 + aa * d;
    c = 1 + aa / c;
    d = 1 / (std::fabs(d) < kTiny ? kTiny : d);
    c = std::fabs(c) < kTiny ? kTiny : c;
    const double step = d * c;
    h *= step;
    if (std::fabs(step - 1) < 1e-15) break;
  }
  return h;
}

// I_x(a, b).
inline double regularized_beta(double a, double b, double x) {
  if (x <= 0) return 0;
  if (x >= 1) return 1;
  const double front = std::exp(std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) + a * std::log(x) + b * std::log1p(-x));
  return x < (a + 1) / (a + b + 2) ? front * beta_fraction(a, b, x) / a : 1 - front * beta_fraction(b, a, 1 - x) / b;
}

// P(a, x), the regularized lower incomplete gamma function.
inline double regularized_gamma(double a, double x) {
  if (x <= 0) return 0;
  const double front = std::exp(-x + a * std::log(x) - std::lgamma(a));
  if (x < a + 1) {  // the series
    double term = 1 / a, sum = term;
    for (double ap = a + 1; std::fabs(term) > 1e-16 * std::fabs(sum); ap += 1) sum += term *= x / ap;
    return sum * front;
  }
  double b = x + 1 - a, c = 1 / kTiny, d = 1 / b, h = d;  // the continued fraction of Q
  for (int i = 1; i <= 400; ++i) {
    const double an = -i * (i - a);
    b += 2;
    d = an * d + b;
    d = 1 / (std::fabs(d) < kTiny ? kTiny : d);
    c = b + an / c;
    c = std::fabs(c) < kTiny ? kTiny : c;
    const double step = d * c;
    h *= step;
    if (std::fabs(step - 1) < 1e-15) break;
  }
  return 1 - front * h;
}

// The x in [lo, hi) (hi grown as needed) where the increasing cdf reaches p.
inline double invert(const std::function<double(double)>& cdf, double p, double lo, double hi) {
  while (cdf(hi) < p) hi *= 2;
  for (int i = 0; i < 200 && hi - lo > 1e-13 * std::max(1.0, std::fabs(hi)); ++i) {
    const double mid = 0.5 * (lo + hi);
    (cdf(mid) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace detail

inline double student_t_cdf(double t, double dof) {
  const double tail = 0.5 * detail::regularized_beta(0.5 * dof, 0.5, dof / (dof + t * t));
  return t > 0 ? 1 - tail : tail;
}

inline double student_t_quantile(double p, double dof) {
  if (p == 0.5) return 0.0;
  if (p < 0.5) return -student_t_quantile(1 - p, dof);
  return detail::invert([dof](double t) { return student_t_cdf(t, dof); }, p, 0.0, 8.0);
}

inline double chi_square_cdf(double x, double dof) { return detail::regularized_gamma(0.5 * dof, 0.5 * x); }

inline double chi_square_quantile(double p, double dof) {
  return detail::invert([dof](double x) { return chi_square_cdf(x, dof); }, p, 0.0, 2.0 * dof + 8.0);
}

// Welch's degrees of freedom for the difference of two means with standard
// errors se1, se2 from n1, n2 values.
inline double welch_dof(double se1, int n1, double se2, int n2) {
  const double v1 = se1 * se1, v2 = se2 * se2;
  return (v1 + v2) * (v1 + v2) / (v1 * v1 / (n1 - 1) + v2 * v2 / (n2 - 1));
}

// The fewest realizations (per configuration when two are compared) for a
// t test at the two-sided `confidence` to find an effect `delta` with
// probability `power`, the realizations scattering by `sd`:
//   n >= k sd^2 (t_{(1+confidence)/2, df} + t_{power, df})^2 / delta^2,
// k = 1 and df = n - 1 against zero, k = 2 and df = 2n - 2 for a difference.
// 0 when no count up to `most` will do.
inline int realizations_needed(double sd, double delta, double confidence, double power, bool two_sample, int most = 100000) {
  if (!(delta > 0) || !(sd >= 0)) return 0;
  for (int n = 2; n <= most; ++n) {
    const double dof = two_sample ? 2.0 * n - 2 : n - 1.0;
    const double z = student_t_quantile(0.5 + 0.5 * confidence, dof) + student_t_quantile(power, dof);
    if (n >= (two_sample ? 2.0 : 1.0) * sd * sd * z * z / (delta * delta)) return n;
  }
  return 0;
}

}  // namespace common
