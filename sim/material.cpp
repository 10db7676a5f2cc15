#include "sim/material.hpp"

#include <cmath>
#include <stdexcept>

#include "sim/contact_law.hpp"

namespace sim {

int MaterialTable::add_material(const Material& m) {
  if (find(m.name) >= 0) throw std::invalid_argument("material '" + m.name + "' defined twice");
  materials_.push_back(m);
  grow();
  return size() - 1;
}

void MaterialTable::grow() {
  const int n = size();
  std::vector<PairCoefficients> next(static_cast<size_t>(n) * n);
  for (int a = 0; a < stride_; ++a)
    for (int b = 0; b < stride_; ++b) next[a * n + b] = pairs_[a * stride_ + b];
  pairs_ = std::move(next);
  stride_ = n;
}

int MaterialTable::find(const std::string& name) const {
  for (int i = 0; i < size(); ++i)
    if (materials_[i].name == name) return i;
  return -1;
}

void MaterialTable::set_interaction(int a, int b, const PairInteraction& p) {
  const Material& m1 = materials_.at(a);
  const Material& m2 = materials_.at(b);
  PairCoefficients c;
  const double inv_e = (1.0 - m1.poisson_ratio * m1.poisson_ratio) / m1.youngs_modulus +
                       (1.0 - m2.poisson_ratio * m2.poisson_ratio) / m2.youngs_modulus;
  const double inv_g = 2.0 * (2.0 - m1.poisson_ratio) * (1.0 + m1.poisson_ratio) / m1.youngs_modulus +
                       2.0 * (2.0 - m2.poisson_ratio) * (1.0 + m2.poisson_ratio) / m2.youngs_modulus;
  c.effective_youngs = 1.0 / inv_e;
  c.effective_shear = 1.0 / inv_g;
  c.friction = p.friction;
  c.restitution = p.restitution;
  c.rolling_friction = p.rolling_friction;
  c.beta = damping_beta(p.restitution);
  c.beta_clipped = damping_beta_clipped(p.restitution);
  c.sqrt_two_youngs = std::sqrt(2.0 * c.effective_youngs);
  c.sqrt_eight_shear = std::sqrt(8.0 * c.effective_shear);
  c.step_stiffness = HertzHistory::step_stiffness(c.effective_youngs, c.effective_shear);
  c.defined = true;
  pairs_[a * stride_ + b] = c;
  pairs_[b * stride_ + a] = c;
}

double damping_beta(double e) {
  if (e >= 1.0) return 0.0;
  const double l = std::log(e);
  return l / std::sqrt(l * l + M_PI * M_PI);
}

// Dimensionless impact: x'' = -x^1.5 - c x^0.25 x', x(0)=0, x'(0)=1, with
// c = -sqrt(5) beta (from k_n = 4/3 E* sqrt(R* d), S_n = 2 E* sqrt(R* d),
// gamma_n = -2 sqrt(5/6) beta sqrt(S_n m*), m* = 1, 4/3 E* sqrt(R*) = 1).
double hertz_restitution(double beta, bool clip) {
  const double c = -std::sqrt(5.0) * beta;
  auto acc = [&](double x, double v) {
    if (x <= 0.0) return 0.0;
    double f = x * std::sqrt(x) + c * std::sqrt(std::sqrt(x)) * v;
    if (clip && f < 0.0) f = 0.0;
    return -f;
  };
  const double h = 2.0e-4;
  double x = 0.0, v = 1.0;
  for (int it = 0; it < 10000000; ++it) {
    const double k1x = v, k1v = acc(x, v);
    const double k2x = v + 0.5 * h * k1v, k2v = acc(x + 0.5 * h * k1x, v + 0.5 * h * k1v);
    const double k3x = v + 0.5 * h * k2v, k3v = acc(x + 0.5 * h * k2x, v + 0.5 * h * k2v);
    const double k4x = v + h * k3v, k4v = acc(x + h * k3x, v + h * k3v);
    const double xn = x + h / 6.0 * (k1x + 2 * k2x + 2 * k3x + k4x);
    const double vn = v + h / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v);
    // Once separating with no force left the rebound speed is final.
    if (xn <= 0.0 || (vn < 0.0 && acc(xn, vn) == 0.0)) return -vn;
    x = xn;
    v = vn;
  }
  throw std::runtime_error("hertz_restitution: impact did not end");
}

double damping_beta_clipped(double e) {
  if (e >= 1.0) return 0.0;
  // e_clipped(beta) falls monotonically from 1 at beta = 0; clipping limits how
  // much a contact can dissipate, so small e needs beta below -1 (heavier damping
  // than the formula for e -> 0 would give).
  double lo = -20.0, hi = 0.0;  // e(lo) ~ 1e-3 < e <= e(hi) = 1
  for (int it = 0; it < 50; ++it) {
    const double mid = 0.5 * (lo + hi);
    if (hertz_restitution(mid, true) > e) hi = mid; else lo = mid;
    if (hi - lo < 1e-10) break;
  }
  return 0.5 * (lo + hi);
}

}  // namespace sim
