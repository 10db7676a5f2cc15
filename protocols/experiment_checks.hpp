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

}  // namespace protocols
