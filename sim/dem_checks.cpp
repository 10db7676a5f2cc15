// The guards of a run: energy (kinetic, gravitational, elastic) and its
// check, finite and in-domain grains, and the message for an excessive overlap.
#include "sim/dem_system.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include "sim/contact_law.hpp"
#include "sim/timestep.hpp"

namespace sim {

// The message for an excessive overlap: the worst contact (found by a serial
// scan, on this rare path only), its closing speed, and whether the time step
// is above the Hertz bound for that pair at that speed (the likely cause).
std::string DemSystem::describe_overlap(double worst_ratio) const {
  std::ostringstream os;
  os.precision(3);
  double best = -1.0, speed = 0.0, bound = 0.0;
  std::string who;
  auto consider = [&](double ratio, double v, const PairCoefficients& pc, double r_eff, double m_eff, const std::string& name) {
    if (!(ratio > best)) return;
    best = ratio;
    speed = v;
    who = name;
    bound = v > 0.0 ? kHertzFraction * hertz_contact_time(pc.effective_youngs, r_eff, m_eff, v) : 0.0;
  };
  const int rows = static_cast<int>(list_.offset.size()) - 1;
  for (int i = 0; i < rows; ++i)
    for (int k = list_.offset[i]; k < list_.offset[i + 1]; ++k) {
      const int j = list_.neighbor[k];
      const Vec3 d = p_.position(i) - p_.position(j);
      const double r = norm(d), rsum = p_.radius[i] + p_.radius[j];
      if (r >= rsum) continue;
      const double v = r > 0 ? std::fabs(dot(p_.velocity(i) - p_.velocity(j), d * (1.0 / r))) : norm(p_.velocity(i) - p_.velocity(j));
      consider((rsum - r) / std::min(p_.radius[i], p_.radius[j]), v, materials_.pair(p_.material[i], p_.material[j]),
               p_.radius[i] * p_.radius[j] / rsum, p_.mass[i] * p_.mass[j] / (p_.mass[i] + p_.mass[j]),
               "grains " + std::to_string(p_.id[i]) + " and " + std::to_string(p_.id[j]));
    }
  for (std::size_t w = 0; w < walls_.size(); ++w)
    for (int i : wall_grains_[w].candidates) {
      Vec3 n;
      const double gap = walls_[w].surface_gap(p_.position(i), p_.radius[i], n);
      if (gap >= 0.0) continue;
      consider(-gap / p_.radius[i], std::fabs(dot(p_.velocity(i), n)), materials_.pair(p_.material[i], walls_[w].material),
               p_.radius[i], p_.mass[i], "grain " + std::to_string(p_.id[i]) + " and wall " + walls_[w].name);
    }
  os << "excessive overlap at t = " << time_ << " s (step " << steps_ << "): ";
  if (best >= 0.0) os << who << " overlap by ";
  os << worst_ratio * 100.0 << "% of the smaller radius (limit " << settings_.max_overlap_ratio * 100.0 << "%)";
  if (best >= 0.0) {
    os << " at a closing speed of " << speed << " m/s; ";
    if (bound > 0.0 && last_dt_ > bound)
      os << "likely cause: dt " << last_dt_ << " s is above the Hertz bound " << bound << " s for that pair at that speed";
    else
      os << "likely cause: overlapping input, or a load beyond what the contact stiffness can carry at this radius";
  } else {
    os << "; the state may be non-finite (blow-up)";
  }
  return os.str();
}

double DemSystem::elastic_energy() const {
  double e = 0.0;
  const int rows = static_cast<int>(list_.offset.size()) - 1;
  for (int i = 0; i < rows; ++i)
    for (int k = list_.offset[i]; k < list_.offset[i + 1]; ++k) {
      const int j = list_.neighbor[k];
      const Vec3 d = p_.position(i) - p_.position(j);
      const double rsum = p_.radius[i] + p_.radius[j], r = norm(d);
      if (r >= rsum) continue;
      const double delta = rsum - r, r_eff = p_.radius[i] * p_.radius[j] / rsum;
      const PairCoefficients& pc = materials_.pair(p_.material[i], p_.material[j]);
      const double xi2 = list_.shear_x[k] * list_.shear_x[k] + list_.shear_y[k] * list_.shear_y[k] + list_.shear_z[k] * list_.shear_z[k];
      e += HertzHistory::elastic_energy(pc, r_eff, delta, xi2);
    }
  for (std::size_t w = 0; w < walls_.size(); ++w)
    for (int i : wall_grains_[w].candidates) {
      Vec3 n;
      const double gap = walls_[w].surface_gap(p_.position(i), p_.radius[i], n);
      if (gap >= 0.0) continue;
      const Vec3& xi = wall_grains_[w].shear[i];
      e += HertzHistory::elastic_energy(materials_.pair(p_.material[i], walls_[w].material), p_.radius[i], -gap, dot(xi, xi));
    }
  return e;
}

std::vector<double> DemSystem::contact_load() const {
  std::vector<double> load(p_.size(), 0.0);
  const int rows = static_cast<int>(list_.offset.size()) - 1;
  for (int i = 0; i < rows; ++i)
    for (int k = list_.offset[i]; k < list_.offset[i + 1]; ++k) {
      const int j = list_.neighbor[k];
      const double rsum = p_.radius[i] + p_.radius[j], r = norm(p_.position(i) - p_.position(j));
      if (r >= rsum) continue;
      const double delta = rsum - r, r_eff = p_.radius[i] * p_.radius[j] / rsum;
      const double f = HertzHistory::elastic_normal_force(materials_.pair(p_.material[i], p_.material[j]), r_eff, delta);
      load[i] += f;
      load[j] += f;
    }
  for (std::size_t w = 0; w < walls_.size(); ++w)
    for (int i : wall_grains_[w].candidates) {
      Vec3 n;
      const double gap = walls_[w].surface_gap(p_.position(i), p_.radius[i], n);
      if (gap >= 0.0) continue;
      load[i] += HertzHistory::elastic_normal_force(materials_.pair(p_.material[i], walls_[w].material), p_.radius[i], -gap);
    }
  return load;
}

void DemSystem::check_energy() {
  const double kinetic = kinetic_energy(), elastic = elastic_energy();
  const double e = kinetic + potential_energy() + elastic;
  if (!std::isfinite(e)) {
    check_finite();  // names the grain
    throw SimulationError("the energy is not finite at t = " + std::to_string(time_) + " s (blow-up)");
  }
  if (energy_.valid) {
    // Floor: a millionth of the grains' weight times their radius (a bed at rest).
    double floor = 0.0;
    for (std::size_t i = 0; i < p_.size(); ++i) floor += 1e-6 * p_.mass[i] * norm(settings_.gravity) * p_.radius[i];
    const double rise = e - energy_.reference, allowed = settings_.energy_tolerance * energy_.scale + floor;
    if (rise > allowed) {
      std::ostringstream os;
      os.precision(3);
      os << "energy rose by " << rise << " J without a source between step " << energy_.step << " and step " << steps_
         << " (t = " << time_ << " s); the kinetic + elastic energy was " << energy_.scale << " J (tolerance "
         << settings_.energy_tolerance * 100.0 << "%). ";
      // Likely cause: the step against the Hertz bound of the fastest grain on the stiffest pair.
      double vmax = 0.0;
      for (std::size_t i = 0; i < p_.size(); ++i) vmax = std::max(vmax, norm(p_.velocity(i)));
      double bound = 1e300;
      for (std::size_t a = 0; a < p_.size() && vmax > 0; a += std::max<std::size_t>(1, p_.size() / 64)) {
        for (const Wall& w : walls_)
          bound = std::min(bound, kHertzFraction * hertz_contact_time(materials_.pair(p_.material[a], w.material).effective_youngs,
                                                                      p_.radius[a], p_.mass[a], vmax));
        bound = std::min(bound, kHertzFraction * hertz_contact_time(materials_.pair(p_.material[a], p_.material[a]).effective_youngs,
                                                                    0.5 * p_.radius[a], 0.5 * p_.mass[a], 2.0 * vmax));
      }
      if (bound < 1e300 && last_dt_ > bound)
        os << "Likely cause: dt " << last_dt_ << " s is above the Hertz bound " << bound << " s at the fastest grain's speed "
           << vmax << " m/s";
      else
        os << "Likely cause: a contact stiffer than the time step resolves (a step near the stability bound), or overlapping input";
      throw SimulationError(os.str());
    }
  }
  energy_.reference = e;
  energy_.scale = kinetic + elastic;
  energy_.valid = true;
  energy_.step = steps_;
}

double DemSystem::kinetic_energy() const {
  double e = 0.0;
  for (std::size_t i = 0; i < p_.size(); ++i) {
    const Vec3 v = p_.velocity(i), w = p_.angular_velocity(i);
    e += 0.5 * p_.mass[i] * dot(v, v) + 0.5 * dot(w, w) / p_.inv_inertia[i];
  }
  return e;
}

double DemSystem::potential_energy() const {
  double e = 0.0;
  for (std::size_t i = 0; i < p_.size(); ++i) e -= p_.mass[i] * dot(settings_.gravity, p_.position(i));
  return e;
}

void DemSystem::check_finite() const {
  for (std::size_t i = 0; i < p_.size(); ++i) {
    const double s = p_.x[i] + p_.y[i] + p_.z[i] + p_.vx[i] + p_.vy[i] + p_.vz[i] + p_.wx[i] + p_.wy[i] + p_.wz[i];
    if (!std::isfinite(s)) {
      std::ostringstream os;
      os << "particle " << p_.id[i] << " has a non-finite state at t = " << time_ << " s, step " << steps_ << " (blow-up)";
      throw SimulationError(os.str());
    }
    if (has_domain_ && (p_.x[i] < domain_lo_.x || p_.y[i] < domain_lo_.y || p_.z[i] < domain_lo_.z || p_.x[i] > domain_hi_.x ||
                        p_.y[i] > domain_hi_.y || p_.z[i] > domain_hi_.z)) {
      std::ostringstream os;
      os << "grain " << p_.id[i] << " left the domain at (" << p_.x[i] << ", " << p_.y[i] << ", " << p_.z[i] << ") m, t = " << time_
         << " s, step " << steps_ << ", speed " << norm(p_.velocity(i))
         << " m/s; likely cause: it passed through a wall (the time step is too large for that speed, or the walls leave a gap)";
      throw SimulationError(os.str());
    }
  }
}

}  // namespace sim
