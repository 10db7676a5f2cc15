#pragma once
#include <string>
#include <vector>

#include <sys/types.h>

#include "protocols/sweep.hpp"

namespace rig_app {

// Runs every job of `w` on this machine, `workers` at a time (one thread
// each), as `rig run` processes of `self_exe`:
//   DIR/sweep.yaml          the sweep file as given
//   DIR/points.csv          each point's axis values
//   DIR/points/pNN/rK/      job (point NN, realization K): a normal result directory
//   DIR/logs/pNN_rK.txt     its output
//   DIR/summary.csv, campaign.h5, figures/   the merged outputs (campaign_outputs.hpp)
// Resumable: a finished job is kept, an interrupted one continues from its
// checkpoint. SIGINT or SIGTERM stops the running jobs at a checkpoint.
// Returns 0 when every job finished.
int run_sweep(const protocols::Sweep& w, const std::string& out_dir, int workers, bool quiet,
              const std::string& self_exe);

// The same jobs handed out by MPI rank 0 to the other ranks (mpirun -n N
// rig sweep ...), one job at a time each, as each asks for the next; rank 0
// writes the outputs. The same results as run_sweep, bit for bit.
int run_sweep_mpi(const protocols::Sweep& w, const std::string& out_dir, bool quiet, const std::string& self_exe);
// True when this process is one rank of several under mpirun.
bool under_mpirun();

// A Slurm job array: writes DIR/sweep.sbatch with one array task per job not
// yet finished, each running `rig sweep FILE --out DIR --task K`; submit it
// with sbatch, then merge with write_campaign_outputs (rig sweep FILE --merge DIR).
void write_slurm_script(const protocols::Sweep& w, const std::string& out_dir, const std::string& self_exe);
// Runs job k (0-based, as SLURM_ARRAY_TASK_ID gives it) alone and marks it
// finished; returns its exit status.
int run_sweep_task(const protocols::Sweep& w, const std::string& out_dir, int k, const std::string& self_exe);

// Prints the points, each with its axis values and the overrides of its cases.
void print_sweep_points(const protocols::Sweep& w);

// Prints each point's expected CPU time per job and the campaign's on `workers`.
void print_sweep_estimate(const protocols::Sweep& w, int workers, const std::string& out_dir = "");


// The parts both ways of running share.
std::string job_name(const protocols::SweepJob& j);  // "pNN/rK"
// Makes DIR's folders, sweep.yaml and points.csv; returns the jobs not yet finished.
std::vector<std::size_t> prepare_sweep_dir(const protocols::Sweep& w, const std::string& out_dir);
// Starts the job's `rig run` (a new run, or --resume of a stopped one) with its output in DIR/logs.
pid_t start_job(const protocols::Sweep& w, const protocols::SweepJob& j, const std::string& out_dir,
              const std::string& self_exe);
void mark_job_done(const protocols::SweepJob& j, const std::string& out_dir, double seconds);

}  // namespace rig_app
