#include "rig/hanging_tube.hpp"

namespace rig {

HangingTube::HangingTube(const sim::DemSystem& sys, std::size_t wall, const MountSpec& mount)
    : wall_(wall), mount_(mount), stiffness_(mount.stiffness()), rest_(sys.walls()[wall].point) {}

void HangingTube::place(sim::DemSystem& sys) const {
  sys.move_wall(wall_, rest_ + common::Vec3{0, 0, displacement()}, common::Vec3{0, 0, velocity()});
}

void HangingTube::after_dem_step(sim::DemSystem& sys) {
  mount_.advance(sys.walls()[wall_].tally.force.z, sys.last_timestep());
  place(sys);
}

void HangingTube::hold(sim::DemSystem& sys, double duration) {
  if (!(duration > 0.0)) return;
  mount_.advance(sys.walls()[wall_].tally.force.z, duration);
  place(sys);
}

double HangingTube::energy() const {
  const double m = mount_.spec().effective_mass, v = velocity(), z = displacement();
  return 0.5 * m * v * v + 0.5 * stiffness_ * z * z;
}

void HangingTube::set_state(sim::DemSystem& sys, const std::vector<double>& s) {
  mount_.set_state(s);
  place(sys);
}

}  // namespace rig
