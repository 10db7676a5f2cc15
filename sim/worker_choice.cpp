#include "sim/worker_choice.hpp"

#include <algorithm>

namespace sim {

void WorkerChoice::begin(Phase p, int workers, double now) {
  phase_ = p;
  workers_ = workers;
  phase_start_ = window_start_ = now;
  phase_steps_ = window_steps_ = 0;
  window_rate_ = 0.0;
  warm_ = p == Phase::Hold || s_.warmup_steps == 0;
}

int WorkerChoice::at_step(double now, int team) {
  if (team != team_) {
    // A new team (the first step, or the grain count crossed the threshold
    // for more threads): nothing measured holds for it.
    team_ = team;
    hold_ = s_.hold_seconds;
    if (team > 1) begin(Phase::One, 1, now);
    else begin(Phase::Hold, 1, now);
    return workers_;
  }
  if (team <= 1) return 1;
  // The step since the last call belongs to the current phase.
  ++phase_steps_;
  ++window_steps_;
  if (!warm_) {
    // A trial is timed from the end of its untimed steps.
    if (phase_steps_ >= s_.warmup_steps) {
      warm_ = true;
      phase_start_ = now;
      phase_steps_ = 0;
    }
    return workers_;
  }
  const double spent = now - phase_start_;
  const bool trial_done = phase_steps_ >= s_.trial_min_steps && spent >= s_.trial_seconds;
  switch (phase_) {
    case Phase::One:
      if (trial_done) {
        one_rate_ = spent / phase_steps_;
        begin(Phase::Team, team, now);
      }
      break;
    case Phase::Team: {
      // A team far slower than one thread (a busy core) is not run for the
      // whole trial: a few steps tell.
      const bool losing = phase_steps_ >= s_.early_steps && spent > s_.losing_factor * one_rate_ * phase_steps_;
      if (trial_done || losing) {
        team_rate_ = spent / phase_steps_;
        ++trials_;
        const bool one_wins = one_rate_ < team_rate_;
        // A clear loser is tried less often (a machine that stays busy).
        const double ratio = one_wins ? team_rate_ / one_rate_ : one_rate_ / team_rate_;
        hold_ = ratio > s_.losing_factor ? std::min(2.0 * hold_, s_.max_hold_seconds) : s_.hold_seconds;
        begin(Phase::Hold, one_wins ? 1 : team, now);
        window_rate_ = one_wins ? one_rate_ : team_rate_;  // the first window is compared with the trial
      }
      break;
    }
    case Phase::Hold: {
      if (spent >= hold_) {
        begin(Phase::One, 1, now);
        break;
      }
      // Windows as long as a trial: a step time that jumps from one window
      // to the next means the load changed (a slow drift, as a bed grows,
      // does not); measure both again now.
      const double w = now - window_start_;
      if (window_steps_ >= s_.trial_min_steps && w >= s_.trial_seconds) {
        const double rate = w / window_steps_;
        if (window_rate_ > 0.0 && rate > s_.slowdown * window_rate_) {
          hold_ = s_.hold_seconds;
          begin(Phase::One, 1, now);
          break;
        }
        window_rate_ = rate;
        window_start_ = now;
        window_steps_ = 0;
      }
      break;
    }
  }
  return workers_;
}

}  // namespace sim
