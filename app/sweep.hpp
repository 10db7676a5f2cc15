#pragma once
#include <string>

#include "protocols/sweep.hpp"

namespace rig_app {

// Runs every job of `w` on this machine, `workers` at a time (one thread
// each), as `rig run` processes of `self_exe`:
//   DIR/sweep.yaml          the sweep file as given
//   DIR/points.csv          each point's axis values
//   DIR/points/pNN/rK/      job (point NN, realization K): a normal result directory
//   DIR/logs/pNN_rK.txt     its output
//   DIR/summary.csv         per point and step: mean, sd and standard error over
//                           the finished realizations of the normalised forces
// Resumable: a finished job is kept, an interrupted one continues from its
// checkpoint. SIGINT or SIGTERM stops the running jobs at a checkpoint.
// Returns 0 when every job finished.
int run_sweep(const protocols::Sweep& w, const std::string& out_dir, int workers, bool quiet,
              const std::string& self_exe);

// Writes DIR/summary.csv from the finished jobs; returns how many there are.
int write_sweep_summary(const protocols::Sweep& w, const std::string& out_dir);

}  // namespace rig_app
