// `rig validate`: check a scene, experiment or sweep file and print what
// would run; `rig default`: the embedded default; `rig reference`: every key
// of an experiment file with its unit, range and meaning.
#include <cstdio>
#include <memory>

#include "command_inputs.hpp"
#include "commands.hpp"
#include "protocols/experiment.hpp"
#include "protocols/experiment_checks.hpp"
#include "protocols/step_filling.hpp"
#include "protocols/sweep.hpp"
#include "sweep.hpp"

namespace rig_app {
namespace {

struct ValidateOptions {
  std::string file;
  std::vector<std::string> overrides;
};

int validate(const ValidateOptions& o) {
  const std::string text = input_text(o.file);
  if (protocols::is_sweep(text)) {
    print_sweep_points(protocols::load_sweep_file(o.file, load_experiment));
    std::printf("ok\n");
    return 0;
  }
  if (protocols::is_experiment(text)) {
    const auto e = load_experiment(o.file, o.overrides);
    std::fputs(protocols::resolved_yaml(e).c_str(), stdout);
    // stdout stays a valid experiment file (rig validate x > y.yaml); the verdict goes to stderr.
    std::printf("# time step %g s\n", protocols::experiment_timestep(e));
    std::fprintf(stderr, "ok\n");
    print_warnings(e);
    return 0;
  }
  refuse_overrides_for_scene(o.overrides);
  const sim::Scene s = load_scene(o.file);
  acquisition_of(s);
  describe_scene(s);
  std::printf("ok\n");
  return 0;
}

}  // namespace

Command add_validate_command(CLI::App& app) {
  auto o = std::make_shared<ValidateOptions>();
  auto* validate_cmd = app.add_subcommand("validate", "check a scene, experiment or sweep file and print what would run");
  validate_cmd->add_option("file", o->file, "experiment, scene or sweep YAML file (no file: the embedded default)");
  add_set_option(validate_cmd, o->overrides);
  return {validate_cmd, [o] { return validate(*o); }};
}

// What `rig run` runs without a file: the paper's reference case.
Command add_default_command(CLI::App& app) {
  auto* show = app.add_subcommand("default", "print the embedded default experiment: the paper's reference case, "
                                             "examples/simulation/reference.yaml");
  return {show, [] {
            std::fputs(protocols::reference_experiment_yaml(), stdout);
            return 0;
          }};
}

// The key reference, from the same tables the reader and writer use.
Command add_reference_command(CLI::App& app) {
  auto markdown = std::make_shared<bool>(false);
  auto* ref = app.add_subcommand("reference", "print every key of an experiment file at its default, with its unit, "
                                              "allowed range and meaning (a valid YAML file to start from)");
  ref->add_flag("--markdown", *markdown, "as the Markdown tables of docs/reference.md");
  return {ref, [markdown] {
            std::fputs((*markdown ? protocols::experiment_keys_markdown() : protocols::experiment_keys_yaml()).c_str(), stdout);
            return 0;
          }};
}

}  // namespace rig_app
