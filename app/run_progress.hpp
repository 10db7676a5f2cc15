// The progress line of `rig run`: where the run is, the time spent and the
// time to go, in place on a terminal (cut to its width) and a plain line a
// minute into a log.
#pragma once
#include <chrono>
#include <string>

#include "protocols/experiment.hpp"
#include "protocols/run_cost.hpp"
#include "protocols/step_filling.hpp"

namespace rig_app {

// A duration as h:mm:ss (days and hours from two days on).
std::string clock_text(double seconds);

class RunProgress {
 public:
  RunProgress(const protocols::Experiment& e, bool quiet);
  // Realization k (0-based) is at p.
  void report(int k, const protocols::ProgressInfo& p);
  // A terminal's line ends before anything else is printed.
  void end_line() const;
  bool on_terminal() const { return tty_; }
  std::chrono::steady_clock::time_point start() const { return t0_; }

 private:
  // The share of the run done, weighted by what each step costs (later steps
  // integrate a deeper bed: protocols::estimate_run_cost), so the time to go
  // does not shrink with a step count that grows cheap steps first.
  double done_fraction(int k, const protocols::ProgressInfo& p) const;
  std::string text(int k, const protocols::ProgressInfo& p, double elapsed, bool brief) const;

  const protocols::Experiment& e_;
  const bool quiet_, tty_;
  const std::chrono::steady_clock::time_point t0_;
  std::chrono::steady_clock::time_point last_line_;
  const protocols::RunCost cost_;
  double expected_seconds_;  // the cost model, scaled by a cached speed probe of this machine
};

}  // namespace rig_app
