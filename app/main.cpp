// `rig`: the command-line front end of the granular-column rig emulator.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>
#include <omp.h>

#include <CLI/CLI.hpp>

#include "protocols/experiment.hpp"

#include "calibrate.hpp"
#include "campaign_outputs.hpp"
#include "common/units.hpp"
#include "common/yaml_reader.hpp"
#include "compare.hpp"
#include "demo.hpp"
#include "plan.hpp"
#include "protocols/experiment_checks.hpp"
#include "protocols/step_filling.hpp"
#include "protocols/sweep.hpp"
#include "rig/acquisition.hpp"
#include "formats/run_archive.hpp"
#include "run_experiment.hpp"
#include "lab_formats/lvm.hpp"
#include "sim/scene.hpp"
#include "sweep.hpp"

namespace {

std::string scene_text(const std::string& file) {
  return file.empty() ? std::string(protocols::reference_experiment_yaml()) : common::read_text_file(file);
}

// A scene may carry a `sensors:` section, as an experiment does: the rig's acquisition.
sim::Scene load(const std::string& file) { return sim::load_scene_file(file, {"sensors"}); }

protocols::Experiment load_experiment_as_given(const std::string& file, const std::vector<std::string>& overrides) {
  if (file.empty()) return protocols::load_experiment_text(protocols::reference_experiment_yaml(), protocols::reference_experiment_name(), overrides);
  return protocols::load_experiment_file(file, overrides);
}

// An error that only the --set arguments bring is blamed on the first of them
// that brings it alone, with the key it conflicts with and where that key is
// ("file:line:col: key: ..." becomes "--set K=V: key (file:line:col): ...").
protocols::Experiment load_experiment(const std::string& file, const std::vector<std::string>& overrides) {
  try {
    return load_experiment_as_given(file, overrides);
  } catch (const common::InputError& all) {
    if (overrides.empty()) throw;
    const std::string text = all.what();
    for (const auto& o : overrides)
      if (text.rfind("--set " + o, 0) == 0) throw;  // already names it
    try {
      load_experiment_as_given(file, {});
    } catch (const common::InputError&) {
      throw all;  // the file itself is wrong
    }
    for (const auto& o : overrides) {
      try {
        load_experiment_as_given(file, {o});
      } catch (const common::InputError& one) {
        std::string m = one.what();
        const std::size_t colon = m.find(": ");
        if (colon != std::string::npos && m.rfind(file.empty() ? "<" : file, 0) == 0) {
          const std::string where = m.substr(0, colon), rest = m.substr(colon + 2);
          const std::size_t key_end = rest.find(": ");
          // The place in the file only when it is a line of it (an unknown key has none).
          const std::string at = where.size() > file.size() && !file.empty() ? " (" + where + ")" : "";
          m = key_end == std::string::npos ? rest + at : rest.substr(0, key_end) + at + rest.substr(key_end);
        }
        throw common::InputError("--set " + o + ": " + m);
      }
    }
    throw common::InputError("the --set arguments together: " + text);
  }
}

// The sensors section, checked against the scene's walls before anything runs.
std::optional<rig::AcquisitionSpec> acquisition_of(const sim::Scene& s) {
  const auto section = s.other_sections.find("sensors");
  if (section == s.other_sections.end()) return std::nullopt;
  const common::YamlReader r(s.source);
  rig::AcquisitionSpec a = rig::read_acquisition(r, section->second);
  for (const auto& ps : a.paths) {
    bool found = false;
    for (const auto& w : s.walls) found = found || w.name == ps.path.wall;
    if (!found) r.fail(section->second, "sensors.paths", "load path '" + ps.path.name + "' reads wall '" + ps.path.wall + "', which the scene does not define");
  }
  return a;
}

// Allowed settings a user should hear about before a run, on stderr.
void print_warnings(const protocols::Experiment& e) {
  for (const std::string& w : protocols::experiment_warnings(e)) std::fprintf(stderr, "warning: %s\n", w.c_str());
}

void describe(const sim::Scene& s) {
  const sim::TimestepBound b = s.bound();
  std::printf("scene        %s\n", s.source.c_str());
  std::printf("particles    %zu\n", s.particles.size());
  std::printf("walls        %zu\n", s.walls.size());
  std::printf("duration     %g s\n", s.duration);
  std::printf("contact law  %s\n", s.law == sim::ContactLaw::Liggghts ? "liggghts" : "corrected");
  std::printf("time step    %g s (%s); stable bound %g s set by the %s\n", s.effective_timestep(),
              s.timestep ? "given" : "automatic", b.stable, b.limiting.c_str());
  std::printf("             Rayleigh time %g s, Hertz time %g s\n", b.rayleigh, b.hertz);
}

}  // namespace

// Number checks whose messages say the bound (CLI11's own print the largest double in full).
CLI::Validator bound_check(bool strict) {
  return CLI::Validator(
      [strict](std::string& v) -> std::string {
        char* end = nullptr;
        const double x = std::strtod(v.c_str(), &end);
        if (end == v.c_str() || *end != '\0' || !std::isfinite(x)) return "'" + v + "' is not a number";
        if (strict ? !(x > 0.0) : !(x >= 0.0)) return std::string("must be ") + (strict ? "above 0" : "0 or more") + ", not " + v;
        return "";
      },
      strict ? "> 0" : ">= 0");
}
const CLI::Validator kPositive = bound_check(true), kNonNegative = bound_check(false);

// Which channels of a lab log are the gauges, and their unit (compare, calibrate).
void add_channel_options(CLI::App* cmd, std::vector<int>& wall, std::vector<int>& base, double& scale,
                         formats::CsvReadOptions& csv) {
  cmd->add_option("--wall", wall, "1-based channel numbers of the wall gauges (default: from the channel names)")
      ->delimiter(',')->check(kPositive);
  cmd->add_option("--base", base, "1-based channel numbers of the base gauges (default: from the channel names)")
      ->delimiter(',')->check(kPositive);
  cmd->add_option("--scale", scale, "kg per unit of the lab channels")->capture_default_str();
  // A catman CSV's layout is found from the file; these settle what it cannot tell.
  auto one_char = [](char& out, const char* allowed) {
    return [&out, allowed](const std::string& v) {
      const std::string s = v == "tab" ? std::string("\t") : v;
      if (s.size() != 1 || std::string(allowed).find(s[0]) == std::string::npos)
        throw CLI::ValidationError(std::string("must be one of ") + (std::string(allowed).find('\t') != std::string::npos ? "';', ',', tab" : "'.', ','") +
                                   ", not '" + v + "'");
      out = s[0];
    };
  };
  cmd->add_option_function<std::string>("--separator", one_char(csv.separator, ";,\t"),
                                         "catman CSV field separator: ';', ',' or tab (default: from the file)");
  cmd->add_option_function<std::string>("--decimal", one_char(csv.decimal_separator, ".,"),
                                         "catman CSV decimal separator: '.' or ',' (default: from the numbers)");
}

int main(int argc, char** argv) {
  // Line-buffered even into a file or pipe: a long run's log shows each step as it ends.
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  CLI::App app{"rig: a virtual granular-column rig (DEM core, rig and sensor models)"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("rig ") + RIG_VERSION);

  std::string run_file, out_dir = "out", law;
  int threads = 0;
  bool quiet = false;
  auto* run = app.add_subcommand("run", "run an experiment or a scene (no file: the embedded default, the paper's reference experiment)");
  run->add_option("file", run_file, "experiment or scene YAML file");
  run->add_option("--out,-o", out_dir, "output directory")->capture_default_str();
  run->add_option("--threads,-j", threads,
                  "threads, fixed (default: a team of all cores, run by one thread or all of them, whichever "
                  "is measured faster; the results are the team's either way)")
      ->check(CLI::Range(0, 1024));
  run->add_option("--law", law, "contact law: liggghts (default) or corrected")
      ->check(CLI::IsMember({"liggghts", "corrected"}));
  run->add_flag("--quiet,-q", quiet, "no progress lines");
  bool brute_force = false, force = false;
  run->add_flag("--force", force, "write into an existing, non-empty output directory");
  run->add_flag("--brute-force", brute_force,
                "every shortcut off: fixed time step, every grain integrated, every window fully integrated");
  std::vector<std::string> overrides;
  run->add_option("--set", overrides, "override an experiment field: key.path=value (repeatable)");
  std::string resume_dir;
  double checkpoint_every = 600.0;
  run->add_option("--checkpoint-every", checkpoint_every,
                  "seconds of run time between checkpoints inside a filling step (0: only at step ends)")
      ->check(kNonNegative)
      ->capture_default_str();
  run->add_option("--resume", resume_dir,
                  "continue an interrupted experiment run in DIR from its checkpoints (same results, bit for bit, with the "
                  "same thread count)");

  rig_app::CompareOptions cmp;
  cmp.out_dir = "out/compare";
  auto* compare = app.add_subcommand("compare", "compare lab strain-gauge logs with a simulation result (same step processing on both)");
  compare->add_option("logs", cmp.logs, "lab logs, one per realization: LabVIEW .lvm or catman .csv")->required();
  compare->add_option("--sim", cmp.sim_dir, "a `rig run` result directory")->required();
  compare->add_option("--out,-o", cmp.out_dir, "where compare.csv, metrics.csv, traces and figures go")->capture_default_str();
  add_channel_options(compare, cmp.wall, cmp.base, cmp.scale, cmp.csv);
  compare->add_option("--tare", cmp.tare_seconds, "tare the lab channels over the first SECONDS (0: already tared)")
      ->check(kNonNegative);
  compare->add_option("--step-mass", cmp.step_mass, "kg poured per step (default: the simulation's)")->check(kPositive);
  compare->add_option("--averaging", cmp.averaging, "s averaged at the end of each step (default: the simulation's)")
      ->check(kPositive);
  compare->add_option("--step-starts", cmp.starts, "pour start times in the lab logs, s (default: found from the pours)")
      ->delimiter(',');

  rig_app::CalibrateOptions cal;
  auto* calibrate = app.add_subcommand("calibrate", "estimate the gauges' noise and the mounts' ring-down from a lab log, as a sensors: section");
  calibrate->add_option("log", cal.log, "a lab log: LabVIEW .lvm or catman .csv")->required();
  calibrate->add_option("--out,-o", cal.out, "the YAML fragment to write")->capture_default_str();
  add_channel_options(calibrate, cal.wall, cal.base, cal.scale, cal.csv);
  calibrate->add_option("--step-mass", cal.step_mass, "kg per pour: find the pours (noise before the first, ring-down after each)")
      ->check(kPositive);
  calibrate->add_option("--step-seconds", cal.step_seconds, "length of a filling step, pour and wait (s)")
      ->check(kPositive)->capture_default_str();
  calibrate->add_option("--quiet-seconds", cal.quiet_seconds, "take the noise from the first SECONDS only")->check(kPositive);
  calibrate->add_option("--require", cal.require,
                        "fields that must be determined on both paths, else exit 3 (resolution, white_share, pink_share, "
                        "hum_share, mains_hz, drift_per_second, natural_frequency, damping_ratio)")
      ->delimiter(',')
      ->check(CLI::IsMember({"resolution", "white_share", "pink_share", "hum_share", "mains_hz", "drift_per_second",
                             "natural_frequency", "damping_ratio"}));

  rig_app::PlanOptions pl;
  std::string plan_file;
  std::vector<std::string> plan_overrides;
  auto* plan = app.add_subcommand("plan", "before building an experiment: expected signal, noise, realizations needed, window, "
                                          "clipping and file sizes, from the sensor model and a short emulation");
  plan->add_option("file", plan_file, "experiment YAML file (no file: the embedded default)");
  plan->add_option("--set", plan_overrides, "override an experiment field: key.path=value (repeatable)");
  plan->add_option("--out,-o", pl.out_dir, "where plan.md and plan.csv go")->capture_default_str();
  plan->add_option("--emulate-steps", pl.emulate_steps, "filling steps to emulate")->check(kPositive)->capture_default_str();
  plan->add_option("--emulate-realizations", pl.emulate_realizations, "realizations to emulate (their spread is the scatter)")
      ->check(CLI::Range(2, 100))->capture_default_str();
  plan->add_option("--confidence", pl.confidence, "two-sided confidence level")->check(CLI::Range(0.5, 0.9999))->capture_default_str();
  plan->add_option("--power", pl.power, "probability of resolving the effect")->check(CLI::Range(0.5, 0.9999))->capture_default_str();
  plan->add_option("--difference", pl.difference, "resolve this difference of wall force / M g between two configurations")
      ->check(kPositive);
  plan->add_option("--threads,-j", pl.threads, "threads of the emulation")->check(kPositive);
  plan->add_option("--campaign", pl.campaign,
                   "plan from a finished campaign instead of an emulation: a rig sweep --out directory, its summary.csv or "
                   "campaign.h5 (seed scatter per step, realizations needed; the sensors from FILE, else the campaign's "
                   "base_experiment.yaml, else the default)");

  std::string sweep_file, sweep_out = "out/sweep";
  int sweep_workers = 0;
  auto* sweep = app.add_subcommand("sweep", "run a campaign: an experiment varied along axes, several realizations per "
                                            "point, jobs side by side on this machine (resumable)");
  sweep->add_option("file", sweep_file, "sweep YAML file (a top-level sweep: section)")->required();
  auto* sweep_out_option =
      sweep->add_option("--out,-o", sweep_out, "output directory (rerun the same command to resume; with --estimate: scale by its finished jobs)")
          ->capture_default_str();
  sweep->add_option("--jobs,-n", sweep_workers, "jobs at once, one thread each (default: one per core)")
      ->check(CLI::Range(1, 1024));
  sweep->add_flag("--quiet,-q", quiet, "no progress lines");
  bool sweep_estimate = false;
  sweep->add_flag("--estimate", sweep_estimate, "print the jobs and their expected CPU time, and run nothing");
  std::string slurm_dir, merge_dir;
  int sweep_task = -1;
  sweep->add_option("--slurm", slurm_dir, "write DIR/sweep.sbatch, a Slurm job array of the unfinished jobs (submit with sbatch)");
  sweep->add_option("--merge", merge_dir, "write DIR/summary.csv from the jobs finished so far (after a Slurm array)");
  sweep->add_option("--task", sweep_task, "run job K alone (0-based; a Slurm array task)")->check(kNonNegative);

  std::vector<std::string> demo_names;
  std::string demo_out = "out/demo";
  bool demo_serve = false;
  int demo_port = 8765;
  auto* demo = app.add_subcommand("demo", "a small pour for teaching, in a browser page: the grains in 3D beside the gauge traces");
  demo->add_option("presets", demo_names, "one or two presets (examples/demo/NAME.yaml) or experiment files, side by side "
                                          "(default: high_pour low_pour)");
  demo->add_option("--out,-o", demo_out, "where demo.html goes (with --serve: the directory served)")->capture_default_str();
  demo->add_option("--set", overrides, "override an experiment field: key.path=value (repeatable)");
  demo->add_flag("--serve", demo_serve, "live mode: a page on http://127.0.0.1:PORT/ whose sliders rerun the scene");
  demo->add_option("--port", demo_port, "port of --serve (on 127.0.0.1 only)")->check(CLI::Range(1024, 65535))->capture_default_str();
  demo->add_flag("--quiet,-q", quiet, "no progress lines");

  std::string validate_file;
  auto* validate = app.add_subcommand("validate", "check a scene, experiment or sweep file and print what would run");
  validate->add_option("file", validate_file, "experiment, scene or sweep YAML file (no file: the embedded default)");
  validate->add_option("--set", overrides, "override an experiment field: key.path=value (repeatable)");

  // One file under two names: what `rig run` runs without a file is the paper's reference case.
  auto* show_default = app.add_subcommand("default", "print the embedded default experiment: the paper's reference case, "
                                                     "examples/simulation/reference.yaml (also: rig reference)");
  show_default->alias("reference");

  // A mistyped command is named, with the closest one; `rig help` is --help.
  if (argc > 1 && argv[1][0] != '-') {
    const std::string cmd = argv[1];
    if (cmd == "help") {
      // `rig help COMMAND` is `rig COMMAND --help`.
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
    if (std::find(names.begin(), names.end(), cmd) == names.end()) {
      std::string list;
      for (const std::string& n : names) list += (list.empty() ? "" : ", ") + n;
      const std::string best = common::did_you_mean(cmd, names);
      std::fprintf(stderr, "rig: unknown command '%s'%s; the commands are %s (rig --help)\n", cmd.c_str(),
                   best.empty() ? "" : (" (did you mean '" + best + "'?)").c_str(), list.c_str());
      return 2;
    }
  }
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
    if (*plan && !pl.campaign.empty()) {
      namespace fs = std::filesystem;
      const fs::path dir = fs::is_directory(pl.campaign) ? fs::path(pl.campaign) : fs::path(pl.campaign).parent_path();
      const std::string base = (dir / "base_experiment.yaml").string();
      const auto e = load_experiment(plan_file.empty() && fs::exists(base) ? base : plan_file, plan_overrides);
      return rig_app::plan_campaign(pl.campaign, e, pl);
    }
    if (*plan) {
      const auto e = load_experiment(plan_file, plan_overrides);
      protocols::experiment_timestep(e);
      return rig_app::plan(e, pl);
    }
    if (*calibrate) {
      if (cal.wall.empty() != cal.base.empty()) throw common::InputError("rig calibrate: give both --wall and --base, or neither");
      return rig_app::calibrate(cal);
    }
    if (*compare) {
      if (cmp.wall.empty() != cmp.base.empty()) throw common::InputError("rig compare: give both --wall and --base, or neither");
      return rig_app::compare(cmp);
    }
    if (*demo) {
      if (demo_serve) {
        if (demo_names.size() > 1 || !overrides.empty())
          throw common::InputError("rig demo --serve: give one preset or file and no --set (the page's sliders set the values)");
        return rig_app::serve_demo(demo_names.empty() ? "high_pour" : demo_names[0], demo_out, demo_port, quiet);
      }
      return rig_app::demo_command(demo_names, demo_out, overrides, quiet);
    }
    if (*show_default) {
      std::fputs(protocols::reference_experiment_yaml(), stdout);
      return 0;
    }
    if (*sweep || (*validate && protocols::is_sweep(scene_text(validate_file)))) {
      const std::string file = *sweep ? sweep_file : validate_file;
      const auto w = protocols::load_sweep_file(file, load_experiment);
      if (*validate) {
        std::printf("%d points x %d realizations = %zu jobs, base %s\n", w.points(), w.realizations, w.jobs().size(),
                    w.experiment_file.empty() ? "the embedded default" : w.experiment_file.c_str());
        for (int p = 0; p < w.points(); ++p) {
          std::printf("  point %d:", p + 1);
          const auto v = w.point_values(p);
          for (std::size_t a = 0; a < v.size(); ++a) std::printf(" %s=%s", w.axes[a].key.c_str(), v[a].c_str());
          for (const auto& a : w.axes)
            if (a.is_cases()) {
              const auto i = std::find(a.values.begin(), a.values.end(), v[&a - w.axes.data()]) - a.values.begin();
              std::string sets;
              for (const auto& o : a.cases[static_cast<std::size_t>(i)]) {
                if (!sets.empty()) sets += ", ";
                sets += o;
              }
              std::printf(" (%s)", sets.empty() ? "the base" : sets.c_str());
            }
          std::printf("\n");
        }
        std::printf("ok\n");
        return 0;
      }
      const std::string self = std::filesystem::read_symlink("/proc/self/exe").string();
      if (!slurm_dir.empty() + !merge_dir.empty() + (sweep_task >= 0) + sweep_estimate > 1)
        throw common::InputError("rig sweep: give one of --estimate, --slurm, --merge and --task");
      if (sweep_estimate) {
        rig_app::print_sweep_estimate(w, sweep_workers > 0 ? sweep_workers : std::max(1, omp_get_num_procs()),
                                      sweep_out_option->count() > 0 ? sweep_out : "");
        return 0;
      }
      if (!slurm_dir.empty()) {
        rig_app::write_slurm_script(w, slurm_dir, self);
        return 0;
      }
      if (!merge_dir.empty()) {
        const int n = rig_app::write_campaign_outputs(w, merge_dir);
        std::printf("%d of %zu jobs finished; wrote %s/summary.csv\n", n, w.jobs().size(), merge_dir.c_str());
        return 0;
      }
      if (sweep_task >= 0) return rig_app::run_sweep_task(w, sweep_out, sweep_task, self);
      if (rig_app::under_mpirun())
        return rig_app::run_sweep_mpi(w, sweep_out, quiet, self);
      const int workers = sweep_workers > 0 ? sweep_workers : std::max(1, omp_get_num_procs());
      return rig_app::run_sweep(w, sweep_out, workers, quiet, self);
    }
    if (*validate && protocols::is_experiment(scene_text(validate_file))) {
      const auto e = load_experiment(validate_file, overrides);
      std::fputs(protocols::resolved_yaml(e).c_str(), stdout);
      // stdout stays a valid experiment file (rig validate x > y.yaml); the verdict goes to stderr.
      std::printf("# time step %g s\n", protocols::experiment_timestep(e));
      std::fprintf(stderr, "ok\n");
      print_warnings(e);
      return 0;
    }
    if (*run && !resume_dir.empty()) {
      if (!run_file.empty() || !overrides.empty() || brute_force || !law.empty())
        throw common::InputError("--resume " + resume_dir + ": the experiment is the one in " + resume_dir +
                              "/experiment.yaml; give no file, --set, --law or --brute-force");
      const std::string file = resume_dir + "/experiment.yaml";
      if (!std::filesystem::is_regular_file(file))
        throw common::InputError("--resume " + resume_dir + ": no " + file + " (not a result directory of rig run)");
      const auto e = protocols::load_experiment_file(file);
      return rig_app::run_experiment(e, resume_dir, threads, quiet, true, checkpoint_every);
    }
    if (*run && protocols::is_experiment(scene_text(run_file))) {
      auto e = load_experiment(run_file, overrides);
      if (law == "corrected") e.law = sim::ContactLaw::Corrected;
      if (law == "liggghts") e.law = sim::ContactLaw::Liggghts;
      if (brute_force) e.shortcuts.all_off();
      protocols::experiment_timestep(e);
      print_warnings(e);
      rig_app::check_output_directory(out_dir, force);  // refuse a too-large step before anything runs
      return rig_app::run_experiment(e, out_dir, threads, quiet, false, checkpoint_every);
    }
    if (!overrides.empty()) throw common::InputError("--set applies to experiment files (with a protocol section), not to scenes");
    if (*validate) {
      const sim::Scene s = load(validate_file);
      acquisition_of(s);
      describe(s);
      std::printf("ok\n");
      return 0;
    }
    if (*run) {
      sim::Scene s = load(run_file);
      if (law == "corrected") s.law = sim::ContactLaw::Corrected;
      if (law == "liggghts") s.law = sim::ContactLaw::Liggghts;
      const auto acq_spec = acquisition_of(s);
      if (acq_spec && acq_spec->layers.count > 0)
        for (auto& w : s.walls)
          if (w.name == acq_spec->layers.wall) w.enable_height_bins(0.0, acq_spec->layers.thickness, acq_spec->layers.count);
      rig_app::check_output_directory(out_dir, force);
      describe(s);
      sim::RunOptions opt;
      opt.threads = threads > 0 ? threads : omp_get_num_procs();
      opt.choose_workers = threads <= 0;
      opt.progress = !quiet;
      std::optional<rig::Acquisition> acq;
      if (acq_spec)
        opt.after_step = [&](const sim::DemSystem& sys) {
          if (!acq) {
            acq.emplace(*acq_spec, sys);
            std::filesystem::create_directories(out_dir);
            acq->record_to(out_dir, false);  // the record on disk while the scene runs
          }
          acq->after_step(sys);
        };
      const sim::RunSummary r = sim::run_scene(s, out_dir, opt);
      std::printf("ran %lld steps of %g s in %.2f s on a team of %d thread(s)%s: %.3g particle-steps/s\n",
                  static_cast<long long>(r.steps), r.timestep, r.wall_seconds, opt.threads,
                  opt.choose_workers && opt.threads > 1 ? " (run by one or all, as measured)" : "",
                  r.steps * double(s.particles.size()) / r.wall_seconds);
      std::printf("final forces by the particles on the walls, normalised by the weight M g = %.6g N:\n",
                  r.total_weight);
      for (const auto& [name, f] : r.final_wall_forces)
        std::printf("  %-10s Fz/(M g) = %+.4f   (Fx, Fy, Fz) = (%.4g, %.4g, %.4g) N\n", name.c_str(),
                    f.z / r.total_weight, f.x, f.y, f.z);
      std::printf("wrote %s/trajectory.csv and %s/wall_forces.csv\n", out_dir.c_str(), out_dir.c_str());
      if (acq) {
        acq->end_record(r.timestep);  // the run stops up to one step short of its duration
        const rig::AcquisitionResult result = acq->finish();
        const auto& records = result.paths;
        const std::size_t n = result.rows;
        formats::write_run_files(out_dir, *acq_spec, result, scene_text(run_file), r.timestep);
        std::printf("acquisition at %g Hz (%zu samples per channel), last 0.1 s mean as the lab reads it:\n",
                    acq_spec->sample_rate, n);
        const std::size_t k0 = n > 200 ? n - 200 : 0;
        std::vector<double> lab(records.size(), 0.0), truth(records.size(), 0.0);
        rig::RecordReader reader(result);
        std::vector<rig::PathRecord> block;
        while (reader.next(block))
          for (std::size_t q = 0; q < block.size(); ++q)
            for (std::size_t i = 0; i < block[q].value_kg.size(); ++i)
              if (reader.first_row() + i >= k0) {
                lab[q] += block[q].value_kg[i];
                truth[q] += block[q].truth_n[i] / common::kGravity;
              }
        for (std::size_t q = 0; q < records.size(); ++q)
          std::printf("  %-6s gauges %+.5f kg, DEM truth %+.5f kg, clipped samples %zu\n", records[q].name.c_str(),
                      lab[q] / (n - k0), truth[q] / (n - k0), records[q].clipped[0] + records[q].clipped[1]);
        for (const auto& st : result.steps) {
          std::printf("  step %d, mean over [%g, %g) s:", st.index, st.window.average_from, st.window.end);
          for (std::size_t k = 0; k < records.size(); ++k)
            std::printf("  %s %+.5f +- %.5f kg (truth %+.5f)", records[k].name.c_str(), st.lab_mean_kg[k], st.lab_sd_kg[k],
                        st.truth_mean_kg[k]);
          std::printf("\n");
        }
        rig::Acquisition::remove_record_files(out_dir, *acq_spec);
        std::printf("wrote %s/acquisition.lvm, %s/acquisition.csv, %s/truth.csv and %s/run.h5\n", out_dir.c_str(),
                    out_dir.c_str(), out_dir.c_str(), out_dir.c_str());
      }
      return 0;
    }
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
