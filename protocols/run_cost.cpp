#include "protocols/run_cost.hpp"

#include <algorithm>
#include <cmath>

#include "protocols/experiment_checks.hpp"
#include "protocols/step_filling.hpp"

namespace protocols {

namespace {

// Measured on the reference (4 mm glass, D = 52 mm, 0.050 kg per step at
// 0.01 kg/s, time step 5.35e-7 s), one thread, default shortcuts, on the
// project's 2-core Xeon at 2.0 GHz with a second job on the other core: the
// run time per grain-second of a step's own grains and of the bed below them
// (step 1 about 330 s, step 2 about 1470 s, medians of 3 seeds), and how long
// a step moves after its pour ends. A current desktop core is 3-5x faster.
constexpr double kReferenceTimestep = 5.35287e-07;  // s
constexpr double kOwnSecondsPerGrainSecond = 0.166;
constexpr double kBedSecondsPerGrainSecond = 0.33;
constexpr double kSettling = 0.8;  // s

}  // namespace

RunCost estimate_run_cost(const Experiment& e) {
  RunCost c;
  const double d = e.particle_diameter, sd = e.particle_diameter_sd;
  // Mean grain volume of the truncated normal sizes, to second order in sd.
  const double mean_mass = e.particle_mass() * (1.0 + 3.0 * (sd * sd) / (d * d));
  const double n = e.step_mass() / mean_mass;
  const double pour = e.pour_duration();
  const double moving = e.shortcuts.quiet_fast_forward ? pour + std::min(kSettling, e.protocol.waiting_time)
                                                       : pour + e.protocol.waiting_time;
  const double scale = kReferenceTimestep / experiment_timestep(e);
  const int steps = e.step_count();
  for (int k = 1; k <= steps; ++k) {
    const double own = n * (moving - 0.5 * pour), bed = n * (k - 1) * moving;
    c.step_seconds.push_back(scale * (kOwnSecondsPerGrainSecond * own + kBedSecondsPerGrainSecond * bed));
    c.seconds += c.step_seconds.back();
  }
  c.grains = n * steps;
  return c;
}

}  // namespace protocols
