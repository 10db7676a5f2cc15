// This machine's DEM speed against the calibration machine of the cost
// estimate (protocols/run_cost.hpp), from a probe of a few seconds.
#pragma once

namespace rig_app {

struct SpeedRatio {
  double ratio = 1.0;   // this machine's time over the calibration machine's (2: twice as slow)
  bool cached = false;  // read from the cache of an earlier probe by this build on this CPU
};

// Runs the probe, or reads its cached result ($RIG_CACHE_DIR, else
// $XDG_CACHE_HOME/rig, else ~/.cache/rig).
SpeedRatio machine_speed_ratio();
// The cached ratio, without probing (1 when none is cached).
double cached_machine_speed_ratio();

}  // namespace rig_app
