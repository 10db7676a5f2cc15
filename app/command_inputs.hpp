// What the commands of `rig` share in reading their inputs: experiment files
// with --set overrides (an error blamed on the override that brings it),
// scenes with a sensors: section, the number checks of options, and the
// channel options of the lab tools.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "lab_formats/lvm.hpp"
#include "protocols/experiment.hpp"
#include "rig/acquisition_spec.hpp"
#include "sim/scene.hpp"

namespace rig_app {

// The text of FILE, or of the embedded default when FILE is empty.
std::string input_text(const std::string& file);

// An experiment file (empty: the embedded default) with its --set overrides.
// An error that only the overrides bring names the first of them that brings
// it alone: "--set K=V: key (file:line:col): ...".
protocols::Experiment load_experiment(const std::string& file, const std::vector<std::string>& overrides);

// The repeatable `--set key.path=value` of the commands that read an experiment.
void add_set_option(CLI::App* cmd, std::vector<std::string>& overrides);
// Refuses --set for a scene (it applies to experiment files only).
void refuse_overrides_for_scene(const std::vector<std::string>& overrides);

// A scene file; it may carry a `sensors:` section, as an experiment does.
sim::Scene load_scene(const std::string& file);

// The scene's sensors section, checked against its walls (none: nullopt).
std::optional<rig::AcquisitionSpec> acquisition_of(const sim::Scene& s);

// Allowed settings a user should hear about before a run, on stderr.
void print_warnings(const protocols::Experiment& e);

// A scene's particles, walls and time step, on stdout.
void describe_scene(const sim::Scene& s);

// A file or folder the program ships (scripts/..., examples/...): in
// PREFIX/share/rig/ beside an installed PREFIX/bin/rig, else in the source
// tree it was built from; empty when neither has it.
std::string shipped_path(const std::string& relative);

// Draws the figures of DIR with a shipped script (through Debian's
// python3-matplotlib, which scripts/setup installs); a note on stderr, not an
// error, when they cannot be drawn.
void draw_figures(const std::string& script, const std::string& dir, bool quiet = false);

// The threads a command takes when none are given: every core of this machine.
int all_cores();

// Option checks whose messages say the bound.
extern const CLI::Validator kPositive, kNonNegative;

// Which channels of a lab log are the gauges, and their unit (compare, calibrate).
void add_channel_options(CLI::App* cmd, std::vector<int>& wall, std::vector<int>& base, double& scale,
                         formats::CsvReadOptions& csv);

}  // namespace rig_app
