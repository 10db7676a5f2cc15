// The commands of `rig`. Each adds its subcommand, with its options, to the
// application and returns what runs it once the command line is parsed (an
// exit code: 0 done, 2 bad input, 3 a run that stopped or a requirement not
// met). The options live as long as the returned function.
#pragma once
#include <functional>

#include <CLI/CLI.hpp>

namespace rig_app {

struct Command {
  CLI::App* sub;
  std::function<int()> run;
};

Command add_run_command(CLI::App& app);       // run_command.cpp
Command add_compare_command(CLI::App& app);   // compare.cpp
Command add_calibrate_command(CLI::App& app); // calibrate.cpp
Command add_plan_command(CLI::App& app);      // plan.cpp
Command add_sweep_command(CLI::App& app);     // sweep.cpp
Command add_demo_command(CLI::App& app);      // demo.cpp
Command add_validate_command(CLI::App& app);  // validate_command.cpp
Command add_default_command(CLI::App& app);   // validate_command.cpp
Command add_reference_command(CLI::App& app); // validate_command.cpp

}  // namespace rig_app
