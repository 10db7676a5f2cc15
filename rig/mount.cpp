#include "rig/mount.hpp"

#include <cmath>
#include <stdexcept>

namespace rig {

double MountSpec::stiffness() const {
  const double w = 2.0 * M_PI * natural_frequency;
  return effective_mass * w * w;
}

MountModel::MountModel(const MountSpec& spec) : spec_(spec) {
  if (!(spec.natural_frequency > 0.0) || !(spec.damping_ratio >= 0.0))
    throw std::invalid_argument("mount: natural frequency must be > 0 and damping ratio >= 0");
}

// exp(M h) for M = [[0, 1, 0], [-w^2, -2 zeta w, w^2], [0, 0, 0]] by scaling and
// squaring of a Taylor series; accurate to rounding for any h.
void MountModel::discretise(double dt) {
  const double w = 2.0 * M_PI * spec_.natural_frequency, z = spec_.damping_ratio;
  double m[3][3] = {{0, 1, 0}, {-w * w, -2 * z * w, w * w}, {0, 0, 0}};
  double norm = 0.0;
  for (auto& r : m)
    for (double& v : r) { v *= dt; norm = std::max(norm, std::fabs(v)); }
  int squarings = 0;
  while (norm > 0.25) { norm *= 0.5; ++squarings; }
  const double scale = std::ldexp(1.0, -squarings);
  for (auto& r : m)
    for (double& v : r) v *= scale;
  double e[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, term[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  for (int k = 1; k <= 18; ++k) {
    double next[3][3] = {};
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        for (int q = 0; q < 3; ++q) next[i][j] += term[i][q] * m[q][j];
        next[i][j] /= k;
      }
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) { term[i][j] = next[i][j]; e[i][j] += next[i][j]; }
  }
  for (int s = 0; s < squarings; ++s) {
    double sq[3][3] = {};
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        for (int q = 0; q < 3; ++q) sq[i][j] += e[i][q] * e[q][j];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) e[i][j] = sq[i][j];
  }
  phi_ = {e[0][0], e[0][1], e[1][0], e[1][1]};
  gamma_ = {e[0][2], e[1][2]};
  cached_dt_ = dt;
}

double MountModel::advance(double force, double dt) {
  if (dt <= 0.0) return x_;
  if (dt != cached_dt_) discretise(dt);
  const double x = phi_[0] * x_ + phi_[1] * v_ + gamma_[0] * force;
  const double v = phi_[2] * x_ + phi_[3] * v_ + gamma_[1] * force;
  x_ = x;
  v_ = v;
  return x_;
}

std::vector<double> MountModel::state() const {
  return {x_, v_, cached_dt_, phi_[0], phi_[1], phi_[2], phi_[3], gamma_[0], gamma_[1]};
}

void MountModel::set_state(const std::vector<double>& s) {
  if (s.size() != 9) throw std::runtime_error("checkpoint: mount state has the wrong shape");
  x_ = s[0]; v_ = s[1]; cached_dt_ = s[2];
  for (int k = 0; k < 4; ++k) phi_[k] = s[3 + k];
  gamma_[0] = s[7]; gamma_[1] = s[8];
}

}  // namespace rig
