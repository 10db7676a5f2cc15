// The stepwise filling protocol: for each step, pour m_s from the hopper at
// the flux (grains enter at random, non-overlapping positions in the release
// region), wait, and take the step's value as the mean over the end of the
// waiting time, through the rig's virtual acquisition and from the DEM.
#pragma once
#include <functional>
#include <string>
#include <vector>

#include "common/state_archive.hpp"
#include "protocols/experiment.hpp"
#include "rig/acquisition.hpp"
#include "sim/dem_system.hpp"

namespace protocols {

struct StepResult {
  int realization = 0, step = 0;
  double loaded_mass_kg = 0.0, fill_height_m = 0.0, h_over_d = 0.0;
  double wall_force_kg = 0.0, base_force_kg = 0.0;          // emulated gauges, window mean
  double dem_wall_force_kg = 0.0, dem_base_force_kg = 0.0;  // exact DEM forces, window mean
  double release_height_m = 0.0;                            // where this step's grains entered
  int grains = 0;                                           // poured this step
  // Fast-forward: when the bed was found quiet (s after the step's start; -1:
  // never) and how much of the window the DEM skipped.
  double quiet_at_s = -1.0, skipped_s = 0.0;
  // Check mode: frozen (at quiet) minus integrated window-mean DEM force, / (M g).
  double check_wall_norm = 0.0, check_base_norm = 0.0;
  long long dem_steps = 0;      // DEM steps integrated in this step
  double wall_seconds = 0.0;    // run time of this step
};

struct RealizationResult {
  std::vector<StepResult> steps;  // completed steps only
  bool interrupted = false;       // stopped by request_stop(); what is here is complete
  rig::AcquisitionResult acquisition;
  rig::AcquisitionSpec acquisition_spec;
  double timestep = 0.0;
  long long dem_steps = 0;
  double max_timestep_used = 0.0, min_timestep_used = 0.0;
};

struct ProgressInfo {
  int realization, step, steps;
  double sim_time, sim_end, grains;
  double asleep = 0, ballistic = 0, timestep = 0, sleeps = 0, wakes = 0;
  int team = 1, workers = 1;  // the DEM's split and the threads running it now
};

// How a realization reports and where it starts.
struct RealizationControl {
  std::function<void(const ProgressInfo&)> progress;
  // ParaView snapshots every e.snapshot_interval go here (none when empty).
  std::string snapshot_dir;
  // Called with the system every frame_interval of DEM time while the DEM
  // runs (not across a fast-forwarded quiet window), for pictures.
  double frame_interval = 0.0;
  std::function<void(const sim::DemSystem& sys)> on_frame;
  // Let the DEM choose by measurement whether one thread or all of them run
  // its team (the results are the team's either way).
  bool choose_workers = false;
  // The load paths' record is kept in files in this directory (see
  // rig::Acquisition::record_to), in memory when empty. A resumed run needs
  // the files of the run that wrote its checkpoint.
  std::string record_dir;
  // Called after every completed step with the complete state (to write as a
  // checkpoint) and the result so far, acquisition included.
  std::function<void(const common::StateArchive& state, const RealizationResult& so_far)> on_step;
  // Continue from a state given to on_step (by a run of the same experiment,
  // realization and thread count: then bit for bit as if never stopped).
  const common::StateArchive* resume = nullptr;
  // Checkpoints inside a step: every this many seconds of run time (0 = only
  // at step ends) and when asked to stop, given to on_checkpoint.
  double checkpoint_seconds = 0.0;
  std::function<void(const common::StateArchive& state)> on_checkpoint;
  // Called when the DEM stops with a SimulationError (before it propagates),
  // with the state at that moment (for inspection; the last on_step state is
  // the one to restart from), the system itself, and the message.
  std::function<void(const common::StateArchive& state, const sim::DemSystem& sys, const std::string& message)> on_failure;
};

// Runs one realization (seeded by the experiment's seed and the index).
RealizationResult run_realization(const Experiment& e, int realization, int threads, const RealizationControl& control);
RealizationResult run_realization(const Experiment& e, int realization, int threads,
                                  const std::function<void(const ProgressInfo&)>& progress = {},
                                  const std::string& snapshot_dir = "");
// Completed steps recorded in a state given to on_step.
std::vector<StepResult> checkpoint_steps(const common::StateArchive& state);
// Whether a checkpoint was taken inside a step (else at a step's end).
bool checkpoint_inside_step(const common::StateArchive& state);

// Asks a running realization to stop (safe to call from a signal handler):
// within 1024 DEM steps, with a checkpoint of the step's place, or before the
// next step begins; the completed steps are kept.
void request_stop();
bool stop_requested();

}  // namespace protocols
