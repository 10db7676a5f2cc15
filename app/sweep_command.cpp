// `rig sweep`: a campaign on this machine's cores, under mpirun, as a Slurm
// job array (--slurm, --task, --merge), or its cost (--estimate).
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "campaign_outputs.hpp"
#include "command_inputs.hpp"
#include "commands.hpp"
#include "sweep.hpp"

namespace rig_app {

void print_sweep_points(const protocols::Sweep& w) {
  std::printf("%d points x %d realizations = %zu jobs, base %s\n", w.points(), w.realizations, w.jobs().size(),
              w.experiment_file.empty() ? "the embedded default" : w.experiment_file.c_str());
  for (int p = 0; p < w.points(); ++p) {
    std::printf("  point %d:", p + 1);
    const auto v = w.point_values(p);
    for (std::size_t a = 0; a < v.size(); ++a) std::printf(" %s=%s", w.axes[a].key.c_str(), v[a].c_str());
    for (const auto& a : w.axes) {
      if (!a.is_cases()) continue;
      const auto i = std::find(a.values.begin(), a.values.end(), v[&a - w.axes.data()]) - a.values.begin();
      std::string sets;
      for (const auto& o : a.cases[static_cast<std::size_t>(i)]) sets += (sets.empty() ? "" : ", ") + o;
      std::printf(" (%s)", sets.empty() ? "the base" : sets.c_str());
    }
    std::printf("\n");
  }
}

namespace {

struct SweepOptions {
  std::string file, out = "out/sweep", slurm_dir, merge_dir;
  int workers = 0, task = -1;
  bool quiet = false, estimate = false;
  CLI::Option* out_option = nullptr;
};

int sweep(const SweepOptions& o) {
  const auto w = protocols::load_sweep_file(o.file, load_experiment);
  const std::string self = std::filesystem::read_symlink("/proc/self/exe").string();
  if (!o.slurm_dir.empty() + !o.merge_dir.empty() + (o.task >= 0) + o.estimate > 1)
    throw common::InputError("rig sweep: give one of --estimate, --slurm, --merge and --task");
  const int workers = o.workers > 0 ? o.workers : all_cores();
  if (o.estimate) {
    print_sweep_estimate(w, workers, o.out_option->count() > 0 ? o.out : "");
    return 0;
  }
  if (!o.slurm_dir.empty()) {
    write_slurm_script(w, o.slurm_dir, self);
    return 0;
  }
  if (!o.merge_dir.empty()) {
    const int n = write_campaign_outputs(w, o.merge_dir);
    std::printf("%d of %zu jobs finished; wrote %s/summary.csv\n", n, w.jobs().size(), o.merge_dir.c_str());
    return 0;
  }
  if (o.task >= 0) return run_sweep_task(w, o.out, o.task, self);
  if (under_mpirun()) return run_sweep_mpi(w, o.out, o.quiet, self);
  return run_sweep(w, o.out, workers, o.quiet, self);
}

}  // namespace

Command add_sweep_command(CLI::App& app) {
  auto o = std::make_shared<SweepOptions>();
  auto* cmd = app.add_subcommand("sweep", "run a campaign: an experiment varied along axes, several realizations per "
                                          "point, jobs side by side on this machine (resumable)");
  cmd->add_option("file", o->file, "sweep YAML file (a top-level sweep: section)")->required();
  o->out_option = cmd->add_option("--out,-o", o->out,
                                  "output directory (rerun the same command to resume; with --estimate: scale by its "
                                  "finished jobs)")
                      ->capture_default_str();
  cmd->add_option("--jobs,-n", o->workers, "jobs at once, one thread each (default: one per core)")
      ->check(CLI::Range(1, 1024));
  cmd->add_flag("--quiet,-q", o->quiet, "no progress lines");
  cmd->add_flag("--estimate", o->estimate, "print the jobs and their expected CPU time, and run nothing");
  cmd->add_option("--slurm", o->slurm_dir, "write DIR/sweep.sbatch, a Slurm job array of the unfinished jobs (submit with sbatch)");
  cmd->add_option("--merge", o->merge_dir, "write DIR/summary.csv from the jobs finished so far (after a Slurm array)");
  cmd->add_option("--task", o->task, "run job K alone (0-based; a Slurm array task)")->check(kNonNegative);
  return {cmd, [o] { return sweep(*o); }};
}

}  // namespace rig_app
