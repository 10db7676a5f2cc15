// How many threads run the DEM team's blocks, chosen by measurement.
//
// The team (the split of the work into blocks) fixes every sum's order, so
// the results depend on it alone; the workers that run the blocks only change
// the run time. A busy machine can make a second thread a loss (a worker
// descheduled behind another job stalls the whole team at every barrier:
// 10-17x slower was measured with other jobs on the 2-core machine), so the
// choice is measured, not assumed: a short trial of the whole team and one of
// a single thread, the faster held for a while, then tried again (the grain
// count grows and the machine's load changes). While one is held, a step rate
// that falls well below its trial's starts new trials at once.
#pragma once

namespace sim {

class WorkerChoice {
 public:
  struct Settings {
    double trial_seconds = 0.2;  // wall time of each trial
    int trial_min_steps = 20;    // and at least this many steps
    double hold_seconds = 10.0;  // the faster is kept this long before the next trials
    double slowdown = 1.5;       // a held choice this much slower than in its trial is tried again
  };
  enum class Phase { Team, One, Hold };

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
  double window_start_ = 0.0;  // the held choice's current check window
  int window_steps_ = 0;
  double team_rate_ = 0.0, one_rate_ = 0.0;
  int trials_ = 0;
};

}  // namespace sim
