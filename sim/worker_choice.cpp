#include "sim/worker_choice.hpp"

namespace sim {

void WorkerChoice::begin(Phase p, int workers, double now) {
  phase_ = p;
  workers_ = workers;
  phase_start_ = window_start_ = now;
  phase_steps_ = window_steps_ = 0;
}

int WorkerChoice::at_step(double now, int team) {
  if (team != team_) {
    // A new team (the first step, or the grain count crossed the threshold
    // for more threads): nothing measured holds for it.
    team_ = team;
    if (team > 1) begin(Phase::Team, team, now);
    else begin(Phase::Hold, 1, now);
    return workers_;
  }
  if (team <= 1) return 1;
  // The step since the last call belongs to the current phase.
  ++phase_steps_;
  ++window_steps_;
  const double spent = now - phase_start_;
  const bool trial_done = phase_steps_ >= s_.trial_min_steps && spent >= s_.trial_seconds;
  switch (phase_) {
    case Phase::Team:
      if (trial_done) {
        team_rate_ = spent / phase_steps_;
        begin(Phase::One, 1, now);
      }
      break;
    case Phase::One:
      if (trial_done) {
        one_rate_ = spent / phase_steps_;
        ++trials_;
        begin(Phase::Hold, one_rate_ < team_rate_ ? 1 : team, now);
      }
      break;
    case Phase::Hold: {
      if (spent >= s_.hold_seconds) {
        begin(Phase::Team, team, now);
        break;
      }
      // A window as long as a trial: much slower than the trial promised
      // means the load changed; measure both again now.
      const double w = now - window_start_;
      if (window_steps_ >= s_.trial_min_steps && w >= s_.trial_seconds) {
        const double rate = w / window_steps_, promised = workers_ == 1 ? one_rate_ : team_rate_;
        if (promised > 0.0 && rate > s_.slowdown * promised) {
          begin(Phase::Team, team, now);
          break;
        }
        window_start_ = now;
        window_steps_ = 0;
      }
      break;
    }
  }
  return workers_;
}

}  // namespace sim
