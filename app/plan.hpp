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
  std::string campaign;           // non-empty: plan from this campaign's summary
};

int plan(const protocols::Experiment& e, const PlanOptions& o);

// From a finished campaign (a `rig sweep` output directory, its summary.csv
// or its campaign.h5) instead of an emulation: the seed scatter per step and
// the realizations needed; `e` gives the sensors' noise and the step mass.
int plan_campaign(const std::string& campaign, const protocols::Experiment& e, const PlanOptions& o);

}  // namespace rig_app
