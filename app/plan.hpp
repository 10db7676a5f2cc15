// `rig plan`: what a lab wants to know before building an experiment, from
// the sensor model and a short emulation of the experiment.
#pragma once
#include <string>

#include "protocols/experiment.hpp"

namespace rig_app {

struct PlanOptions {
  int emulate_steps = 2;          // filling steps emulated (with the shortcuts)
  int emulate_realizations = 2;   // realizations emulated (their spread is the physical scatter)
  double confidence = 0.95;       // two-sided, for the realizations needed
  double power = 0.8;             // probability of resolving the effect
  double difference = 0.0;        // >0: resolve this difference of the normalised wall force (else: the peak)
  int threads = 1;
  std::string out_dir = "out/plan";
};

int plan(const protocols::Experiment& e, const PlanOptions& o);

}  // namespace rig_app
