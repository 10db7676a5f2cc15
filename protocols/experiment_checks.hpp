// Checks of an experiment before a run: the DEM time step against the stable
// bound, and what an experiment allows but a user should hear about.
#pragma once
#include <string>
#include <vector>

#include "protocols/experiment.hpp"

namespace protocols {

// The DEM time step for the experiment, checked against the stable bound
// (throws common::InputError when a given step exceeds it).
double experiment_timestep(const Experiment& e);
// The stable bound for the experiment's grains and release speed (the hard
// bound of the adaptive step).
double experiment_stable_timestep(const Experiment& e);
// What an experiment allows but a user should hear about before a run (rig
// validate and rig run print these on stderr): an adaptive step whose hard
// bound is above the stable bound, sizes no rig has (millimetres given as
// metres), a pouring height above the surface that the tube cannot keep.
std::vector<std::string> experiment_warnings(const Experiment& e);

// The numerics a run resolves once, before its first step: printed in its
// header, stored with each checkpoint and compared when it resumes (another
// kernel width or team gives a valid result, not a bit-identical one).
struct Numerics {
  double timestep = 0.0;      // s, the nominal step (the fixed one without the adaptive step)
  double stable_bound = 0.0;  // s
  bool adaptive = false;
  double timestep_cap = 0.0;  // s, the adaptive step's hard bound
  sim::ContactLaw law = sim::ContactLaw::Liggghts;
  int kernel_lanes = 0;       // contacts the law evaluates at once (0: one at a time)
  std::string kernel_target;  // the instruction set it runs on here
  int team = 1;               // threads the force evaluation is cut for
  // "dt 5.35e-07 s (stable bound 1.07e-06 s, adaptive up to 1.07e-06 s); law liggghts, 8 contacts at a time (AVX3); team of 1"
  std::string text() const;
};
Numerics resolve_numerics(const Experiment& e, int team);

}  // namespace protocols
