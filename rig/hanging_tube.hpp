// The tube hanging on its wall mount (an option; the default tube is rigid):
// a rigid body on the mount's spring and damper in z, driven each DEM step
// by the force the grains exert on it, whose displacement and velocity move
// the tube wall the grains touch, so the tube's motion and ring-down act back
// on the wall friction. The gauges read the same mount: the wall path's
// MountModel integrates the same equation with the same force, so they read
// the tube's displacement times the mount's stiffness.
//
// Sleeping grains keep their frozen wall contacts; the tube's sub-micrometre
// motion does not wake them.
#pragma once
#include <vector>

#include "rig/mount.hpp"
#include "sim/dem_system.hpp"

namespace rig {

class HangingTube {
 public:
  // Wall `wall` of `sys`, at rest where it is now, on a mount of `mount`.
  HangingTube(const sim::DemSystem& sys, std::size_t wall, const MountSpec& mount);
  // After each DEM step: the mount advanced by the step with the grains'
  // force on the tube, the tube moved to its new displacement and velocity.
  void after_dem_step(sim::DemSystem& sys);
  // A quiet interval with the force frozen (the fast-forward of a bed at rest).
  void hold(sim::DemSystem& sys, double duration);
  double displacement() const { return mount_.reading() / stiffness_; }  // m, upward
  double velocity() const { return mount_.rate() / stiffness_; }         // m/s
  // The tube's kinetic energy and its mount's elastic energy (J).
  double energy() const;
  std::vector<double> state() const { return mount_.state(); }
  void set_state(sim::DemSystem& sys, const std::vector<double>& s);

 private:
  void place(sim::DemSystem& sys) const;
  std::size_t wall_;
  MountModel mount_;
  double stiffness_;
  common::Vec3 rest_;  // the wall's point at rest
};

}  // namespace rig
