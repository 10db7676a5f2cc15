#include "protocols/run_cost.hpp"

#include <algorithm>
#include <cmath>

#include "protocols/experiment_checks.hpp"
#include "protocols/step_filling.hpp"

namespace protocols {

namespace {

// Fitted to the reference (4 mm glass, D = 52 mm, 0.050 kg per step at
// 0.01 kg/s, time step 5.35e-7 s nominal) on the 2-core AMD EPYC of
// docs/campaigns.md, one thread, one job alone, default shortcuts: the run
// time per DEM step, per grain-second of a step's own grains (step 1 took
// 47 s; the demo's high pour, 2.0 and 3.9 s per step at 2.1e-6 s) and of the
// bed below them, which rises with the bed's depth as its grains gain
// contacts (steps 2 and 3 took 192 and 361 s; the deep beds of
// bench/filling/bed_rates.py run at 52-57 ns per grain-step), and how long a
// step moves after its pour ends. speed_probe scales them to another machine.
constexpr double kReferenceTimestep = 5.35287e-07;  // s
constexpr double kSecondsPerDemStep = 3e-6;  // the passes' fixed part (list checks, tallies, the energy guard)
constexpr double kRunTimestepFactor = 1.9;   // the adaptive step runs at about this many nominal steps
constexpr double kRealizationSeconds = 1.5;  // start-up, the files and the figures
constexpr double kOwnSecondsPerGrainSecond = 0.0163;
constexpr double kShallowBedSecondsPerGrainSecond = 0.036;  // a bed a few grains deep
constexpr double kDeepBedSecondsPerGrainSecond = 0.054;     // tens of grains deep
constexpr double kDepthScale = 13.0;                        // fill heights in grain diameters
constexpr double kPackingFraction = 0.6;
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
  // The fill height one step adds, in grain diameters.
  const double grain_volume = M_PI * d * d * d / 6.0;
  const double density = e.particle_mass() / grain_volume;
  const double rise = e.step_mass() / (kPackingFraction * density * M_PI * 0.25 * e.tube.tube_diameter * e.tube.tube_diameter) / d;
  const int steps = e.step_count();
  for (int k = 1; k <= steps; ++k) {
    const double own = n * (moving - 0.5 * pour), bed = n * (k - 1) * moving;
    const double bed_rate = kDeepBedSecondsPerGrainSecond -
                            (kDeepBedSecondsPerGrainSecond - kShallowBedSecondsPerGrainSecond) * std::exp(-k * rise / kDepthScale);
    const double dem_steps = moving / ((e.shortcuts.dem.adaptive_timestep ? kRunTimestepFactor : 1.0) * experiment_timestep(e));
    c.step_seconds.push_back(kSecondsPerDemStep * dem_steps + scale * (kOwnSecondsPerGrainSecond * own + bed_rate * bed));
    c.seconds += c.step_seconds.back();
  }
  c.seconds += kRealizationSeconds;
  c.grains = n * steps;
  return c;
}

}  // namespace protocols
