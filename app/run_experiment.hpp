#pragma once
#include <string>

#include "protocols/experiment.hpp"

namespace rig_app {
// Runs every realization of `e` and writes DIR/experiment.yaml, steps.csv,
// summary.csv and realization_<k>/ (acquisition.lvm/.csv, truth.csv, run.h5).
int run_experiment(const protocols::Experiment& e, const std::string& out_dir, int threads, bool quiet);
}
