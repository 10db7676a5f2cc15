// How many threads run the DEM team's blocks, chosen by measurement.
//
// The team (the split of the work into blocks) fixes every sum's order, so
// the results depend on it alone; the workers that run the blocks only change
// the run time. A busy machine can make a second thread a loss (a worker
// descheduled behind another job stalls the whole team at every barrier), so
// the choice is measured, not assumed: a short trial of one thread, then one
// of the whole team (cut short when it is clearly losing), each timed after a
// few untimed steps (a worker that blocked during the other trial wakes, and
// on a VM the host may have halted its idle vCPU), the faster held for
// a while, then tried again (the grain count grows and the machine's load
// changes). A clear loser is tried less often; a step time that jumps between
// two windows of the held choice starts new trials at once.
#pragma once

namespace sim {

class WorkerChoice {
 public:
  struct Settings {
    double trial_seconds = 0.2;      // wall time of each trial
    int trial_min_steps = 20;        // and at least this many steps
    int warmup_steps = 3;            // untimed steps at the start of each trial
    double hold_seconds = 10.0;      // the faster is kept this long before the next trials,
    double max_hold_seconds = 80.0;  // doubled up to this after a clear loss
    double losing_factor = 2.0;      // a clear loss: this many times slower
    int early_steps = 5;             // a team trial clearly losing ends after this many steps
    double slowdown = 1.5;           // a held window this much slower than the last starts trials
  };
  enum class Phase { One, Team, Hold };

  WorkerChoice() = default;
  explicit WorkerChoice(Settings s) : s_(s) {}

  // Called at the start of every step with the wall clock (seconds, any
  // origin) and the team for this step; returns the workers for this step.
  // The time since the previous call is the previous step's.
  int at_step(double now, int team);

  int workers() const { return workers_; }
  Phase phase() const { return phase_; }
  // Mean seconds per step of the last trials (0 before the first).
  double team_step_seconds() const { return team_rate_; }
  double one_step_seconds() const { return one_rate_; }
  int trials() const { return trials_; }  // completed pairs of trials

 private:
  void begin(Phase p, int workers, double now);

  Settings s_;
  int team_ = 0;      // team of the current trials (a new team restarts them)
  int workers_ = 1;
  Phase phase_ = Phase::Hold;
  double phase_start_ = 0.0;
  int phase_steps_ = 0;
  bool warm_ = true;  // a trial's untimed steps are over
  double window_start_ = 0.0;  // the held choice's current check window
  int window_steps_ = 0;
  double window_rate_ = 0.0;   // seconds per step of the last complete window (0: none yet)
  double hold_ = 0.0;          // the current hold
  double team_rate_ = 0.0, one_rate_ = 0.0;
  int trials_ = 0;
};

}  // namespace sim
