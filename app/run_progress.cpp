#include "run_progress.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sys/ioctl.h>
#include <unistd.h>

#include "speed_probe.hpp"

namespace rig_app {

std::string clock_text(double seconds) {
  const long t = std::lround(std::max(0.0, seconds));
  char buf[40];
  if (t >= 48 * 3600)  // "536:37:14" reads as a clock, not as three weeks
    std::snprintf(buf, sizeof buf, "%ld d %ld h", t / 86400, t / 3600 % 24);
  else
    std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", t / 3600, t / 60 % 60, t % 60);
  return buf;
}

namespace {
std::size_t terminal_columns() {
  struct winsize w {};
  if (::ioctl(fileno(stderr), TIOCGWINSZ, &w) == 0 && w.ws_col >= 20) return w.ws_col;
  if (const char* c = std::getenv("COLUMNS"); c && std::atoi(c) >= 20) return static_cast<std::size_t>(std::atoi(c));
  return 80;
}
}  // namespace

RunProgress::RunProgress(const protocols::Experiment& e, bool quiet)
    : e_(e), quiet_(quiet), tty_(!quiet && isatty(fileno(stderr))), t0_(std::chrono::steady_clock::now()),
      last_line_(t0_ - std::chrono::minutes(2)),  // the first line at once
      cost_(protocols::estimate_run_cost(e)),
      expected_seconds_(cost_.seconds * e.realizations * cached_machine_speed_ratio()) {}

double RunProgress::done_fraction(int k, const protocols::ProgressInfo& p) const {
  if (!(cost_.seconds > 0.0)) return (k + p.sim_time / p.sim_end) / e_.realizations;
  const double step_time = e_.pour_duration() + e_.protocol.waiting_time;
  double spent = 0.0;
  for (int s = 0; s + 1 < p.step && s < static_cast<int>(cost_.step_seconds.size()); ++s) spent += cost_.step_seconds[s];
  if (p.step >= 1 && p.step <= static_cast<int>(cost_.step_seconds.size())) {
    // Within a step the DEM runs through the pour and the settling after it (then the quiet window is skipped).
    const double into = p.sim_time - (p.step - 1) * step_time;
    spent += cost_.step_seconds[p.step - 1] * std::clamp(into / (e_.pour_duration() + 0.8), 0.0, 1.0);
  }
  return (k + spent / cost_.seconds) / e_.realizations;
}

std::string RunProgress::text(int k, const protocols::ProgressInfo& p, double el, bool brief) const {
  const double done = done_fraction(k, p);
  // The run's own pace once it has run a while and done a little; before, the cost model's.
  const bool paced = el > 30.0 && done > 0.02;
  const std::string eta = paced ? clock_text(el * (1.0 - done) / done)
                                : expected_seconds_ > 0.0 ? clock_text(std::max(0.0, expected_seconds_ * (1.0 - done))) : "?";
  const char* estimating = paced ? "" : " (estimating)";
  char line[320];
  if (brief)
    std::snprintf(line, sizeof line, "realization %d/%d, step %d/%d, %s elapsed, about %s to go%s", k + 1, e_.realizations,
                  p.step, p.steps, clock_text(el).c_str(), eta.c_str(), estimating);
  else
    std::snprintf(line, sizeof line,
                  "realization %d/%d, step %d/%d, %s elapsed, about %s to go%s; t %.2f of %.2f s, %.0f grains (%.0f asleep, "
                  "%.0f in flight), dt %.2g s, %d/%d threads",
                  k + 1, e_.realizations, p.step, p.steps, clock_text(el).c_str(), eta.c_str(), estimating, p.sim_time,
                  p.sim_end, p.grains, p.asleep, p.ballistic, p.timestep, p.workers, p.team);
  return line;
}

void RunProgress::report(int k, const protocols::ProgressInfo& p) {
  if (quiet_) return;
  const auto now = std::chrono::steady_clock::now();
  const double el = std::chrono::duration<double>(now - t0_).count();
  // Not on a terminal: a plain line a minute, so a log shows the run is alive.
  if (!tty_ && std::chrono::duration<double>(now - last_line_).count() < 60.0) return;
  last_line_ = now;
  if (tty_) {
    // One line, cut to the terminal's width, so it updates in place instead of wrapping;
    // a narrow terminal keeps what matters: the step, the time spent and the time to go.
    const std::size_t width = terminal_columns();
    std::string line = text(k, p, el, false);
    if (line.size() + 3 > width) line = text(k, p, el, true);
    if (line.size() + 3 > width) line = line.substr(0, width > 6 ? width - 6 : 0) + "...";
    line.resize(width - 1, ' ');
    std::fprintf(stderr, "\r%s", line.c_str());
  } else {
    std::printf("  %s\n", text(k, p, el, false).c_str());
  }
  if (std::getenv("RIG_PROGRESS_LOG")) std::fprintf(stderr, " sleeps %.0f wakes %.0f\n", p.sleeps, p.wakes);
}

void RunProgress::end_line() const {
  if (tty_) std::fprintf(stderr, "\n");
}

}  // namespace rig_app
