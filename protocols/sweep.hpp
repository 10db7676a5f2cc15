// A campaign: one experiment varied along axes, several realizations per
// point. A sweep file names the base experiment, the axes (any experiment
// key, a list of values or a range), how the axes combine (every
// combination, or side by side) and the realizations. Each point x
// realization is one job: the base with the point's overrides and the
// realization's seed, run as a one-realization experiment.
//
//   sweep:
//     experiment: reference.yaml     # relative to this file; omitted: the embedded default
//     set: {protocol.steps: 3}       # overrides for every point
//     axes:
//       - {key: tube.roughness, values: [smooth, P40]}
//       - {key: protocol.release_height, range: {from: 0.1, to: 0.3, step: 0.1}}
//       - cases:                     # named sets of overrides: the paper's "cases"
//           reference: {}
//           P40: {tube.roughness: P40}
//     combine: grid                  # grid | zip
//     realizations: 3
//     seed: 1                        # realization k runs seed + k - 1 at every point
#pragma once
#include <string>
#include <vector>

#include "protocols/experiment.hpp"

namespace protocols {

struct SweepAxis {
  std::string key;                  // an experiment key path, e.g. tube.roughness; "case" for cases
  std::vector<std::string> values;  // as --set would take them; for cases, the case names
  // For a cases axis: the overrides (key=value) of each case, one list per value.
  std::vector<std::vector<std::string>> cases;

  bool is_cases() const { return !cases.empty(); }
  // The overrides that value i of this axis brings.
  std::vector<std::string> overrides(std::size_t i) const;
};

struct SweepJob {
  int point = 0;        // 0-based
  int realization = 1;  // 1-based
  long long seed = 1;
  std::vector<std::string> overrides;  // the sweep's `set`, the point's axis values, and the seed
  double cpu_seconds = 0.0;            // expected, one thread (protocols/run_cost.hpp)
};

struct Sweep {
  std::string file;             // the sweep file
  std::string experiment_file;  // the base experiment, "" for the embedded default
  std::vector<std::string> common;  // `set`, as key=value
  std::vector<SweepAxis> axes;
  bool zip = false;
  int realizations = 1;
  long long seed = 1;
  std::vector<double> point_cpu_seconds;  // expected per job of each point, one thread

  int points() const;
  // The axis values of point p, one per axis.
  std::vector<std::string> point_values(int p) const;
  // Every override of point p: `set`, then each axis's.
  std::vector<std::string> point_overrides(int p) const;
  // Every job, point by point and realization by realization; the seed of a
  // job depends on its realization alone, never on who runs it.
  std::vector<SweepJob> jobs() const;
  // Indices into jobs(): the longest expected first, so that the last jobs to
  // start are short ones. Among equal costs realization 1 of every point goes
  // first, then realization 2: a campaign stopped early has every point.
  std::vector<std::size_t> longest_first(const std::vector<std::size_t>& subset) const;
};

// Reads and validates a sweep file: every refusal names the file, line and
// key. Each point's experiment is loaded once, so an axis over a key that
// does not exist, or a value out of its range, is refused before anything
// runs. `load_base(file, overrides)` loads the base ("" = embedded default).
using ExperimentLoader = Experiment (*)(const std::string& file, const std::vector<std::string>& overrides);
Sweep load_sweep_file(const std::string& path, ExperimentLoader load_base);
// True if the YAML text is a sweep file (top-level `sweep:`).
bool is_sweep(const std::string& text);

}  // namespace protocols
