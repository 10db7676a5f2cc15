// `rig run`: an experiment (the embedded default without a file), the
// continuation of an interrupted one (--resume), or a scene, with the rig's
// acquisition when the scene has a sensors: section.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "command_inputs.hpp"
#include "commands.hpp"
#include "common/units.hpp"
#include "formats/run_archive.hpp"
#include "protocols/experiment_checks.hpp"
#include "protocols/step_filling.hpp"
#include "rig/acquisition.hpp"
#include "run_experiment.hpp"

namespace rig_app {
namespace {

struct RunOptions {
  std::string file, out_dir = "out", law, resume_dir;
  int threads = 0;
  bool quiet = false, brute_force = false, force = false;
  std::vector<std::string> overrides;
  double checkpoint_every = 600.0;
};

std::vector<std::string> law_names() {
  std::vector<std::string> names;
  for (const auto& [name, l] : sim::contact_law_names()) names.push_back(name);
  return names;
}

void apply_law(const std::string& law, sim::ContactLaw& to) {
  for (const auto& [name, l] : sim::contact_law_names())
    if (name == law) to = l;
}

int resume_experiment(const RunOptions& o) {
  if (!o.file.empty() || !o.overrides.empty() || o.brute_force || !o.law.empty())
    throw common::InputError("--resume " + o.resume_dir + ": the experiment is the one in " + o.resume_dir +
                             "/experiment.yaml; give no file, --set, --law or --brute-force");
  const std::string file = o.resume_dir + "/experiment.yaml";
  if (!std::filesystem::is_regular_file(file))
    throw common::InputError("--resume " + o.resume_dir + ": no " + file + " (not a result directory of rig run)");
  const auto e = protocols::load_experiment_file(file);
  return run_experiment(e, o.resume_dir, o.threads, o.quiet, true, o.checkpoint_every);
}

int new_experiment(const RunOptions& o) {
  auto e = load_experiment(o.file, o.overrides);
  apply_law(o.law, e.law);
  if (o.brute_force) e.shortcuts.all_off();
  protocols::experiment_timestep(e);
  print_warnings(e);
  check_output_directory(o.out_dir, o.force);  // refuse a too-large step before anything runs
  return run_experiment(e, o.out_dir, o.threads, o.quiet, false, o.checkpoint_every);
}

// The acquisition of a scene run, on stdout: the last 0.1 s as the lab reads
// it, and each step's window.
void print_acquisition(const rig::AcquisitionSpec& spec, const rig::AcquisitionResult& result) {
  const auto& records = result.paths;
  const std::size_t n = result.rows;
  std::printf("acquisition at %g Hz (%zu samples per channel), last 0.1 s mean as the lab reads it:\n",
              spec.sample_rate, n);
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
                lab[q] / (n - k0), truth[q] / (n - k0), records[q].clipped());
  for (const auto& st : result.steps) {
    std::printf("  step %d, mean over [%g, %g) s:", st.index, st.window.average_from, st.window.end);
    for (std::size_t k = 0; k < records.size(); ++k)
      std::printf("  %s %+.5f +- %.5f kg (truth %+.5f)", records[k].name.c_str(), st.lab_mean_kg[k], st.lab_sd_kg[k],
                  st.truth_mean_kg[k]);
    std::printf("\n");
  }
}

void print_scene_summary(const sim::Scene& s, const sim::RunSummary& r, const sim::RunOptions& opt,
                         const std::string& out_dir) {
  std::printf("ran %lld steps of %g s in %.2f s on a team of %d thread(s)%s: %.3g particle-steps/s\n",
              static_cast<long long>(r.steps), r.timestep, r.wall_seconds, opt.threads,
              opt.choose_workers && opt.threads > 1 ? " (run by one or all, as measured)" : "",
              r.steps * double(s.particles.size()) / r.wall_seconds);
  std::printf("final forces by the particles on the walls, normalised by the weight M g = %.6g N:\n", r.total_weight);
  for (const auto& [name, f] : r.final_wall_forces)
    std::printf("  %-10s Fz/(M g) = %+.4f   (Fx, Fy, Fz) = (%.4g, %.4g, %.4g) N\n", name.c_str(), f.z / r.total_weight,
                f.x, f.y, f.z);
  std::printf("wrote %s/trajectory.csv and %s/wall_forces.csv\n", out_dir.c_str(), out_dir.c_str());
}

int scene(const RunOptions& o) {
  refuse_overrides_for_scene(o.overrides);
  sim::Scene s = load_scene(o.file);
  apply_law(o.law, s.law);
  const auto spec = acquisition_of(s);
  if (spec && spec->layers.count > 0)
    for (auto& w : s.walls)
      if (w.name == spec->layers.wall) w.enable_height_bins(0.0, spec->layers.thickness, spec->layers.count);
  check_output_directory(o.out_dir, o.force);
  describe_scene(s);
  sim::RunOptions opt;
  opt.threads = o.threads > 0 ? o.threads : all_cores();
  opt.choose_workers = o.threads <= 0;
  opt.progress = !o.quiet;
  std::optional<rig::Acquisition> acq;
  if (spec)
    opt.after_step = [&](const sim::DemSystem& sys) {
      if (!acq) {
        acq.emplace(*spec, sys);
        std::filesystem::create_directories(o.out_dir);
        acq->record_to(o.out_dir, false);  // the record on disk while the scene runs
      }
      acq->after_dem_step(sys);
    };
  const sim::RunSummary r = sim::run_scene(s, o.out_dir, opt);
  print_scene_summary(s, r, opt, o.out_dir);
  if (!acq) return 0;
  acq->end_record(r.timestep);  // the run stops up to one step short of its duration
  const rig::AcquisitionResult result = acq->finish();
  formats::write_run_files(o.out_dir, *spec, result, input_text(o.file), r.timestep);
  print_acquisition(*spec, result);
  rig::Acquisition::remove_record_files(o.out_dir, *spec);
  const char* d = o.out_dir.c_str();
  std::printf("wrote %s/acquisition.lvm, %s/acquisition.csv, %s/truth.csv and %s/run.h5\n", d, d, d, d);
  return 0;
}

}  // namespace

Command add_run_command(CLI::App& app) {
  auto o = std::make_shared<RunOptions>();
  auto* run = app.add_subcommand("run", "run an experiment or a scene (no file: the embedded default, the paper's reference experiment)");
  run->add_option("file", o->file, "experiment or scene YAML file");
  run->add_option("--out,-o", o->out_dir, "output directory")->capture_default_str();
  run->add_option("--threads,-j", o->threads,
                  "threads, fixed (default: a team of all cores, run by one thread or all of them, whichever "
                  "is measured faster; the results are the team's either way)")
      ->check(CLI::Range(0, 1024));
  run->add_option("--law", o->law, "contact law: liggghts (default) or corrected")
      ->check(CLI::IsMember(law_names()));
  run->add_flag("--quiet,-q", o->quiet, "no progress lines");
  run->add_flag("--force", o->force, "write into an existing, non-empty output directory");
  run->add_flag("--brute-force", o->brute_force,
                "every shortcut off: fixed time step, every grain integrated, every window fully integrated");
  add_set_option(run, o->overrides);
  run->add_option("--checkpoint-every", o->checkpoint_every,
                  "seconds of run time between checkpoints inside a filling step (0: only at step ends)")
      ->check(kNonNegative)
      ->capture_default_str();
  run->add_option("--resume", o->resume_dir,
                  "continue an interrupted experiment run in DIR from its checkpoints (same results, bit for bit, with the "
                  "same thread count)");
  return {run, [o] {
            if (!o->resume_dir.empty()) return resume_experiment(*o);
            if (protocols::is_experiment(input_text(o->file))) return new_experiment(*o);
            return scene(*o);
          }};
}

}  // namespace rig_app
