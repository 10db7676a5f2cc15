// What a filling realization costs, in CPU seconds on one thread, before it
// runs. With the default shortcuts a step integrates the grains while they
// move: its pour and the settling after it, then the quiet window is
// fast-forwarded. Every grain of the bed stays awake during a pour, so step k
// integrates its own grains (arriving at a steady rate through the pour) and
// the bed of the k - 1 earlier steps:
//   grain-seconds_k = n (T - P / 2) + n (k - 1) T,   T = P + settling
// with n grains per step and a pour of P seconds. Run time is that over the
// time step, times a cost per grain-step measured on the reference (separate
// rates for a step's own grains, mostly in flight or in a thin layer, and for
// a bed's, rising with its depth as its grains gain contacts). The rates are
// the calibration machine's (docs/campaigns.md); app/speed_probe scales them
// to the machine at hand.
#pragma once
#include <vector>

#include "protocols/experiment.hpp"

namespace protocols {

struct RunCost {
  std::vector<double> step_seconds;  // CPU seconds of each step, one thread, on the calibration machine
  double seconds = 0.0;              // of one realization
  double grains = 0.0;               // in the tube at the end
};

RunCost estimate_run_cost(const Experiment& e);

}  // namespace protocols
