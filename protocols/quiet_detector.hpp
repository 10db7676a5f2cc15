// The bed at rest. Once a step's grains are all in, the DEM is sampled every
// millisecond; the bed is quiet when, for `quiet_confirmation`, no grain is in
// flight or faster than `quiet_speed` and the tube's and the base's vertical
// forces each stay within a band of `quiet_force_change` of the loaded weight.
// A sample that breaks the test starts the confirmation again.
#pragma once
#include "protocols/experiment.hpp"
#include "sim/dem_system.hpp"

namespace protocols {

// Where the detection stands; trivially copyable, so a mid-step checkpoint
// keeps it as it is. Index 0 is the tube, 1 the base (N, z).
struct QuietState {
  double next_sample = 0.0;   // s, DEM time
  double quiet_since = -1.0;  // s, DEM time the confirmation began (-1: not quiet)
  double f_lo[2] = {0, 0}, f_hi[2] = {0, 0};
  double frozen[2] = {0, 0};  // the forces when quiet was confirmed
  bool found = false;
};

class QuietDetector {
 public:
  QuietDetector(const ShortcutSpec& spec, const sim::DemSystem& sys);
  // Samples `sys` when a sample is due; true at the sample that confirms the
  // quiet (then state.frozen holds the forces). `weight` (N) is the loaded
  // weight the force bands refer to.
  bool sample(const sim::DemSystem& sys, double weight);

  QuietState state;

 private:
  const ShortcutSpec& spec_;
  int wall_[2] = {-1, -1};
};

}  // namespace protocols
