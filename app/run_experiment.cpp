// `rig run` of an experiment: every realization, its outputs after every
// completed step, checkpoints inside long steps, resume, and the state at a
// numerical failure.
#include "run_experiment.hpp"

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <sstream>
#include <sys/resource.h>
#include <unistd.h>

#include "common/yaml_reader.hpp"
#include "formats/checkpoint_file.hpp"
#include "formats/run_archive.hpp"
#include "formats/vtk_output.hpp"
#include "protocols/experiment_checks.hpp"
#include "protocols/step_filling.hpp"
#include "sim/wide_law.hpp"
#include "command_inputs.hpp"
#include "run_outputs.hpp"
#include "run_progress.hpp"

namespace rig_app {
namespace {

namespace fs = std::filesystem;
using StepTable = std::vector<std::vector<protocols::StepResult>>;

void print_step(const protocols::Experiment& e, const protocols::StepResult& s) {
  std::printf("  realization %d step %2d: M = %.4f kg, h/d = %5.1f, wall %+.5f kg (%+.4f M), base %.5f kg (%.4f M); "
              "DEM wall %+.5f, base %.5f kg\n",
              s.realization + 1, s.step, s.loaded_mass_kg, s.h_over_d, s.wall_force_kg, s.wall_force_kg / s.loaded_mass_kg,
              s.base_force_kg, s.base_force_kg / s.loaded_mass_kg, s.dem_wall_force_kg, s.dem_base_force_kg);
  if (s.quiet_at_s >= 0)
    std::printf("      quiet %.2f s into the step; DEM skipped %.2f s; %lld DEM steps in %.1f s%s\n", s.quiet_at_s, s.skipped_s,
                s.dem_steps, s.wall_seconds,
                e.shortcuts.check_fast_forward
                    ? (" (check: frozen - integrated = " + std::to_string(s.check_wall_norm) + " M wall, " +
                       std::to_string(s.check_base_norm) + " M base)").c_str()
                    : "");
  else
    std::printf("      never quiet; %lld DEM steps in %.1f s\n", s.dem_steps, s.wall_seconds);
  if (const std::string note = e.short_pour_note(s.grains); !note.empty())
    std::fprintf(stderr, "rig: warning: realization %d step %d: %s\n", s.realization + 1, s.step, note.c_str());
  std::fflush(stdout);
}

std::string shortcut_list(const protocols::Experiment& e) {
  const auto& sc = e.shortcuts;
  std::string on;
  if (sc.quiet_fast_forward) on += sc.check_fast_forward ? " quiet-window check (integrated)," : " quiet-window fast-forward,";
  if (sc.dem.sleeping) on += " sleeping grains,";
  if (sc.dem.sleeping && sc.deep_bed_depth > 0) on += " deep-bed rest during the pour,";
  if (sc.dem.ballistic) on += " ballistic flight,";
  if (sc.dem.adaptive_timestep) on += " adaptive time step,";
  if (on.empty()) on = " none (brute force),";
  on.pop_back();
  return on;
}

void print_header(const protocols::Experiment& e, const std::string& out_dir, int threads, bool measured, double bytes) {
  std::printf("experiment   %s (%s)\n", e.name.c_str(), e.source.c_str());
  std::printf("protocol     %d steps of %.4g kg (%d grains) at %.4g kg/s (%.3g s pour), %.4g s per step, mean of the last %.4g s\n",
              e.step_count(), e.step_mass(), static_cast<int>(std::llround(e.step_mass() / e.particle_mass())), e.flux(),
              e.pour_duration(), e.pour_duration() + e.protocol.waiting_time, e.protocol.averaging_window);
  std::printf("runs         %d realization(s), each on a team of %d thread(s)%s\n", e.realizations, threads,
              measured && threads > 1 ? ", run by one or all, as measured" : "");
  std::printf("numerics     %s\n", protocols::resolve_numerics(e, threads).text().c_str());
  std::printf("outputs      %s (acquisition files about %.0f MB)\n", out_dir.c_str(), bytes / 1e6);
  std::printf("shortcuts   %s\n", shortcut_list(e).c_str());
}

// A numerical failure: the state at that moment (HDF5 and a ParaView frame)
// and the diagnostics beside the outputs; the checkpoint of the last
// completed step stays the one to restart from.
void write_failure(const std::string& dir, const common::StateArchive& st, const sim::DemSystem& sys,
                   const std::string& message) {
  try {
    formats::write_checkpoint(dir + "/failure_state.h5", st, {{"creator", "rig run"}, {"failure", message}});
    formats::VtkSeries(dir, "failure").write_frame(sys);
    const auto& d = sys.diagnostics();
    std::ostringstream os;
    os << "rig run stopped: " << message << "\n"
       << "time " << sys.time() << " s, DEM step " << sys.step_count() << ", last dt " << sys.last_timestep() << " s\n"
       << "grains " << sys.particles().size() << " (" << d.asleep << " asleep, " << d.ballistic << " in flight)\n"
       << "largest overlap " << d.max_overlap_ratio << " of the smaller radius, fastest grain " << d.max_speed << " m/s\n"
       << "kinetic energy " << sys.kinetic_energy() << " J\n"
       << "the state at the failure: failure_state.h5, failure_0.vtp (ParaView); the last completed step (if "
          "any) is in checkpoint.h5\n";
    write_file_atomically(dir + "/failure.txt", os.str());
    std::fprintf(stderr, "rig: wrote %s/failure.txt, failure_state.h5 and failure_0.vtp\n", dir.c_str());
  } catch (const std::exception& ex) {
    std::fprintf(stderr, "rig: could not write the failure state: %s\n", ex.what());
  }
}

// One run of an experiment into its directory.
class ExperimentRun {
 public:
  ExperimentRun(const protocols::Experiment& e, const std::string& out_dir, int requested_threads, bool quiet, bool resume,
                double checkpoint_seconds)
      : e_(e), out_dir_(out_dir), resolved_(protocols::resolved_yaml(e)), requested_threads_(requested_threads),
        // 0 = all cores (a resumed realization: as many as it was run with).
        threads_(requested_threads > 0 ? requested_threads : all_cores()), resume_(resume),
        checkpoint_seconds_(checkpoint_seconds), progress_(e, quiet), all_(e.realizations), team_(e.realizations, threads_) {}

  int run() {
    const double bytes = estimated_output_bytes(e_);
    if (!resume_) check_free_space(out_dir_, bytes);
    fs::create_directories(out_dir_);
    const OutputLock lock(out_dir_);
    if (!resume_) clear_previous_outputs(out_dir_);
    if (!resume_) write_file_atomically(out_dir_ + "/experiment.yaml", resolved_);
    print_header(e_, out_dir_, threads_, requested_threads_ <= 0, bytes);
    // Ctrl-C or SIGTERM: finish the current DEM step and exit 130; every
    // completed step is already written.
    std::signal(SIGINT, [](int) { protocols::request_stop(); });
    std::signal(SIGTERM, [](int) { protocols::request_stop(); });
    bool interrupted = false;
    for (int k = 0; k < e_.realizations && !interrupted; ++k) interrupted = realization(k);
    return finish(interrupted);
  }

 private:
  const protocols::Experiment& e_;
  const std::string out_dir_, resolved_;
  const int requested_threads_, threads_;
  const bool resume_;
  const double checkpoint_seconds_;
  RunProgress progress_;
  StepTable all_;
  std::vector<int> team_;  // per realization: the team it runs with (a resumed one: as it was run)

  std::string dir(int k) const { return out_dir_ + "/realization_" + std::to_string(k + 1); }

  void write_tables() const {
    write_file_atomically(out_dir_ + "/steps.csv", steps_csv(all_));
    write_file_atomically(out_dir_ + "/summary.csv", summary_csv(all_));
  }

  void write_checkpoint(int k, const common::StateArchive& st, std::size_t steps_completed, bool inside_step) const {
    std::map<std::string, std::string> attrs = {{"creator", "rig run"}, {"experiment", resolved_},
                                                {"numerics", protocols::resolve_numerics(e_, team_[k]).text()},
                                                {"realization", std::to_string(k + 1)},
                                                {"steps_completed", std::to_string(steps_completed)}};
    if (inside_step) attrs["inside_step"] = "yes";
    formats::write_checkpoint(dir(k) + "/checkpoint.h5", st, attrs);
  }

  // Realization k's checkpoint, when resuming: its completed steps into all_,
  // its thread count; false when it was complete already.
  bool pick_up(int k, common::StateArchive& state, int& threads) {
    const std::string checkpoint = dir(k) + "/checkpoint.h5";
    std::map<std::string, std::string> attrs;
    state = formats::read_checkpoint(checkpoint, &attrs);
    // The same experiment, whichever build wrote the checkpoint: both resolved
    // again by this one, without the first line (it names the file).
    auto body = [](const std::string& t) { return t.substr(std::min(t.size(), t.find('\n'))); };
    std::string saved;
    try {
      saved = protocols::resolved_yaml(protocols::load_experiment_text(attrs["experiment"], checkpoint));
    } catch (const common::InputError&) {
    }
    if (body(saved) != body(resolved_))
      throw common::InputError(checkpoint + ": the checkpoint is of another experiment than " + out_dir_ + "/experiment.yaml");
    const int saved_threads = state.get_value<std::int32_t>("protocol/threads");
    if (requested_threads_ <= 0) threads = saved_threads;
    // Another team or kernel width: valid, but the force sums run in another order.
    const std::string now = protocols::resolve_numerics(e_, threads).text();
    if (attrs.count("numerics") && attrs["numerics"] != now)
      std::fprintf(stderr, "rig: note: realization %d was run with the numerics\n  %s\nand continues with\n  %s\nthe result "
                           "is valid but not bit-identical to an uninterrupted run\n", k + 1, attrs["numerics"].c_str(), now.c_str());
    else if (!attrs.count("numerics") && saved_threads != threads)
      std::fprintf(stderr, "rig: note: realization %d was run with %d thread(s) and continues with %d: the result is "
                           "valid but not bit-identical to an uninterrupted run\n", k + 1, saved_threads, threads);
    all_[k] = protocols::checkpoint_steps(state);
    if (static_cast<int>(all_[k].size()) >= e_.step_count()) {
      std::printf("  realization %d: complete in the checkpoint (%zu steps)\n", k + 1, all_[k].size());
      rig::Acquisition::remove_record_files(dir(k), e_.sensors);
      return false;
    }
    const bool inside = protocols::checkpoint_inside_step(state);
    std::printf("  realization %d: resuming %s step %zu\n", k + 1, inside ? "inside" : "after", all_[k].size() + (inside ? 1 : 0));
    return true;
  }

  // After every step: the acquisition files, run.h5, steps.csv and
  // summary.csv for what is complete, then the checkpoint (so a checkpoint
  // of step n implies step n's outputs are on disk). Each file is written
  // beside its target and renamed over it.
  void step_done(int k, const common::StateArchive& st, const protocols::RealizationResult& r) {
    const std::string partial = dir(k) + "/.partial";
    fs::create_directories(partial);
    formats::write_run_files(partial, r.acquisition_spec, r.acquisition, resolved_, r.timestep);
    for (const auto& f : fs::directory_iterator(partial)) fs::rename(f.path(), dir(k) + "/" + f.path().filename().string());
    fs::remove(partial);
    all_[k] = r.steps;
    write_tables();
    write_checkpoint(k, st, r.steps.size(), false);
    progress_.end_line();
    print_step(e_, r.steps.back());
  }

  // Realization k; true when a signal stopped it.
  bool realization(int k) {
    const std::string d = dir(k);
    fs::create_directories(d);
    if (e_.snapshot_interval > 0) fs::create_directories(d + "/snapshots");
    protocols::RealizationControl control;
    control.progress = [this, k](const protocols::ProgressInfo& p) { progress_.report(k, p); };
    // Without -j the threads that run the team are chosen by measurement
    // (a busy machine never makes the run slower than one thread); the
    // results are the team's either way.
    control.choose_workers = requested_threads_ <= 0;
    control.record_dir = d;  // the load paths' record on disk: memory does not grow with the record
    if (e_.snapshot_interval > 0) control.snapshot_dir = d + "/snapshots";
    common::StateArchive state;
    int threads = threads_;
    if (resume_ && fs::exists(d + "/checkpoint.h5")) {
      if (!pick_up(k, state, threads)) return false;
      control.resume = &state;
    }
    team_[k] = threads;
    control.on_step = [this, k](const common::StateArchive& st, const protocols::RealizationResult& r) { step_done(k, st, r); };
    control.on_failure = [d](const common::StateArchive& st, const sim::DemSystem& sys, const std::string& message) {
      write_failure(d, st, sys, message);
    };
    // Inside a long step: a checkpoint every checkpoint_seconds of run time,
    // and one when Ctrl-C or SIGTERM stops the run.
    control.checkpoint_seconds = checkpoint_seconds_;
    control.on_checkpoint = [this, k](const common::StateArchive& st) {
      write_checkpoint(k, st, protocols::checkpoint_steps(st).size(), true);
    };
    const protocols::RealizationResult r = protocols::run_realization(e_, k, threads, control);
    progress_.end_line();
    if (!r.interrupted && static_cast<int>(r.steps.size()) >= e_.step_count())
      rig::Acquisition::remove_record_files(d, r.acquisition_spec);
    if (!r.steps.empty()) std::printf("  time step used: %.3g to %.3g s\n", r.min_timestep_used, r.max_timestep_used);
    return r.interrupted;
  }

  int finish(bool interrupted) const {
    write_tables();
    bool any = false, checkpointed = false;
    for (int k = 0; k < e_.realizations; ++k) {
      any = any || !all_[k].empty();
      checkpointed |= fs::exists(dir(k) + "/checkpoint.h5");
    }
    if (!any) {
      std::fprintf(stderr, "rig: interrupted before the first step was complete; nothing to summarise yet%s%s\n",
                   checkpointed ? ". Continue with: rig run --resume " : "", checkpointed ? out_dir_.c_str() : "");
      return 130;
    }
    std::printf("wrote %s/experiment.yaml, steps.csv, summary.csv and realization_*/ (acquisition.lvm, acquisition.csv, "
                "truth.csv, run.h5)\n", out_dir_.c_str());
    // Peak resident memory of the emulation itself (before the plotting child).
    struct rusage ru {};
    getrusage(RUSAGE_SELF, &ru);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - progress_.start()).count();
    std::printf("run time %.1f s, peak resident memory %.1f MB\n", wall, ru.ru_maxrss / 1024.0);
    draw_figures("scripts/plot_run.py", out_dir_);
    if (!interrupted) return 0;
    std::fprintf(stderr, "rig: interrupted; the outputs hold every completed step. Continue with: rig run --resume %s\n",
                 out_dir_.c_str());
    return 130;
  }
};

}  // namespace

int run_experiment(const protocols::Experiment& e, const std::string& out_dir, int requested_threads, bool quiet, bool resume,
                   double checkpoint_seconds) {
  return ExperimentRun(e, out_dir, requested_threads, quiet, resume, checkpoint_seconds).run();
}

}  // namespace rig_app
