#include "protocols/pour.hpp"

#include <algorithm>
#include <cmath>

#include "common/units.hpp"

namespace protocols {

double highest_grain_top(const sim::ParticleArrays& p) {
  double h = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) h = std::max(h, p.z[i] + p.radius[i]);
  return h;
}

StepPour::StepPour(const Experiment& e, const HopperStream& hopper, int step, double z_release, const sim::DemSystem& sys,
                   common::Xoshiro256& rng)
    : e_(e), hopper_(hopper), z_release_(z_release), rate_(e.flux() / e.particle_mass()),
      grains_(e.grains_per_step()),
      material_(e.materials.find(e.particle_material)) {
  state.next_arrival = step * (e.pour_duration() + e.protocol.waiting_time) + interval(rng);
  state.fall_time = std::sqrt(2.0 * std::max(0.0, z_release - highest_grain_top(sys.particles())) / common::kGravity);
}

double StepPour::interval(common::Xoshiro256& rng) const {
  return e_.hopper.poisson_arrivals ? -std::log(1.0 - rng.uniform()) / rate_ : 1.0 / rate_;
}

void StepPour::add_due_grains(sim::DemSystem& sys, common::Xoshiro256& rng) {
  const double d = e_.particle_diameter;
  while (state.poured < grains_ && sys.time() >= state.next_arrival) {
    // This grain's size: a normal distribution cut at 2 sd (as
    // largest_particle_diameter()), or one size.
    double ri = 0.5 * d;
    if (e_.particle_diameter_sd > 0) {
      double z;
      do z = rng.normal(); while (std::fabs(z) > 2.0);
      ri = 0.5 * (d + e_.particle_diameter_sd * z);
    }
    bool placed = false;
    for (int attempt = 0; attempt < 50 && !placed; ++attempt) {
      const common::Vec3 at = hopper_.draw_position(rng);
      const common::Vec3 pos{at.x, at.y, z_release_ - d * rng.uniform()};
      bool free = true;
      const auto& q = sys.particles();
      for (std::size_t j = 0; j < q.size() && free; ++j) {
        const double dz = pos.z - q.z[j], reach = ri + q.radius[j];
        if (std::fabs(dz) >= reach) continue;
        const double dx = pos.x - q.x[j], dy = pos.y - q.y[j];
        free = dx * dx + dy * dy + dz * dz >= reach * reach * 1.0001;
      }
      if (!free || std::hypot(pos.x, pos.y) > 0.5 * e_.tube.tube_diameter - ri) continue;
      const std::size_t idx = sys.add_particle(pos, hopper_.draw_velocity(rng), {}, ri, material_);
      state.poured_mass += sys.particles().mass[idx];
      state.last_added = sys.time();
      placed = true;
    }
    if (!placed) return;  // no room this DEM step: the grain tries again on the next
    state.next_arrival += interval(rng);
    ++state.poured;
  }
}

bool StepPour::fallen(const sim::DemSystem& sys) const {
  return all_added() && sys.diagnostics().ballistic == 0 && sys.time() >= state.last_added + state.fall_time;
}

}  // namespace protocols
