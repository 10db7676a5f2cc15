#pragma once
#include <string>

#include "protocols/experiment.hpp"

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

// Refuses (common::InputError) an output directory that exists and is not empty,
// unless `force`; and one that is a file.
void check_output_directory(const std::string& out_dir, bool force);
// A duration as h:mm:ss, for progress lines.
std::string clock_text(double seconds);

// Bytes the acquisition files of a run will take (LVM, catman CSV, truth CSV,
// HDF5: about 300 bytes per 2000 Hz sample row, measured), and a refusal
// (common::InputError) when the file system has less than that free.
double estimated_output_bytes(const protocols::Experiment& e);
void check_free_space(const std::string& out_dir, double bytes);
}
