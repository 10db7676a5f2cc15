// The sensor noise on a filling step's value: what one realization's step
// mean scatters by when the load does not change, from the rig's own gauge
// chain (white, 1/f and mains as the sensors have them). `rig plan` sizes
// experiments with it; `rig compare` uses it as the uncertainty of a side
// that has only one realization.
#pragma once

#include "rig/acquisition.hpp"

namespace rig {

// Standard deviation (kg) of a path's mean over each step's last `averaging`
// seconds, from `records` noise-only records of the planned length
// (pre-record + steps x step_time), each path the sum of its gauges.
double step_noise_sd(const AcquisitionSpec& spec, const PathSensors& ps, int steps, double step_time, double averaging, int records);

}  // namespace rig
