#pragma once
#include <string>

#include "protocols/experiment.hpp"
#include "run_outputs.hpp"
#include "run_progress.hpp"

namespace rig_app {
// Runs every realization of `e` and writes DIR/experiment.yaml, steps.csv,
// summary.csv and realization_<k>/ (acquisition.lvm/.csv, truth.csv, run.h5,
// checkpoint.h5), all of them after every completed step. With `resume`, DIR
// holds an earlier run of `e`: complete realizations are kept and the others
// continue from their checkpoints (or start, without one).
// A checkpoint is also taken every `checkpoint_seconds` of run time inside a
// step (0 = only at step ends) and when the run is stopped by a signal.
int run_experiment(const protocols::Experiment& e, const std::string& out_dir, int threads, bool quiet, bool resume = false,
                   double checkpoint_seconds = 600.0);

}  // namespace rig_app
