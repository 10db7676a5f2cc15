// `rig`: the command-line front end of the granular-column rig emulator. The
// commands are declared in their own files (commands.hpp); here they are put
// together, the command line is parsed, and every refusal gets its exit code.
#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "commands.hpp"
#include "common/yaml_reader.hpp"
#include "lab_formats/lvm.hpp"
#include "sim/dem_system.hpp"

namespace {

// `rig help [COMMAND]` is `rig [COMMAND] --help`; a mistyped command is
// named, with the closest one. Returns an exit code, or -1 to go on parsing.
int help_or_unknown(const CLI::App& app, int argc, char** argv) {
  if (argc <= 1 || argv[1][0] == '-') return -1;
  const std::string cmd = argv[1];
  if (cmd == "help") {
    const CLI::App* sub = nullptr;
    if (argc > 2)
      for (const CLI::App* s : app.get_subcommands({}))
        if (s->check_name(argv[2])) sub = s;
    if (argc > 2 && !sub) {
      std::fprintf(stderr, "rig: no command '%s' to help with (rig help lists them)\n", argv[2]);
      return 2;
    }
    std::fputs(sub ? sub->help().c_str() : app.help().c_str(), stdout);
    return 0;
  }
  std::vector<std::string> names;
  for (const CLI::App* sub : app.get_subcommands({})) {
    names.push_back(sub->get_name());
    for (const std::string& a : sub->get_aliases()) names.push_back(a);
  }
  if (std::find(names.begin(), names.end(), cmd) != names.end()) return -1;
  std::string list;
  for (const std::string& n : names) list += (list.empty() ? "" : ", ") + n;
  const std::string best = common::did_you_mean(cmd, names);
  std::fprintf(stderr, "rig: unknown command '%s'%s; the commands are %s (rig --help)\n", cmd.c_str(),
               best.empty() ? "" : (" (did you mean '" + best + "'?)").c_str(), list.c_str());
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  // Line-buffered even into a file or pipe: a long run's log shows each step as it ends.
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  CLI::App app{"rig: a virtual granular-column rig (DEM core, rig and sensor models)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("rig ") + RIG_VERSION);
  const std::vector<rig_app::Command> commands = {
      rig_app::add_run_command(app),      rig_app::add_compare_command(app),  rig_app::add_calibrate_command(app),
      rig_app::add_plan_command(app),     rig_app::add_sweep_command(app),    rig_app::add_demo_command(app),
      rig_app::add_validate_command(app), rig_app::add_default_command(app), rig_app::add_reference_command(app)};
  if (const int code = help_or_unknown(app, argc, argv); code >= 0) return code;
  // Every command-line error exits with 2, as every input error does.
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // Help and version print as CLI11 makes them; an error in the style of
    // every other refusal, with the command whose help says more.
    if (e.get_exit_code() == 0) return app.exit(e);
    std::string command;
    for (const CLI::App* sub : app.get_subcommands()) command = " " + sub->get_name();
    std::fprintf(stderr, "rig: error: %s (see: rig%s --help)\n", e.what(), command.c_str());
    return 2;
  }
  try {
    for (const rig_app::Command& c : commands)
      if (*c.sub) return c.run();
  } catch (const common::InputError& e) {
    std::fprintf(stderr, "rig: error: %s\n", e.what());
    return 2;
  } catch (const formats::LvmError& e) {  // a lab log that cannot be read
    std::fprintf(stderr, "rig: error: %s\n", e.what());
    return 2;
  } catch (const sim::SimulationError& e) {
    std::fprintf(stderr, "rig: simulation stopped: %s\n", e.what());
    return 3;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rig: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
