#include "run_experiment.hpp"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <map>
#include <omp.h>
#include <sstream>
#include <sys/file.h>
#include <sys/ioctl.h>
#include <sys/resource.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include "common/yaml_reader.hpp"
#include "formats/checkpoint_file.hpp"
#include "speed_probe.hpp"
#include "formats/run_archive.hpp"
#include "formats/vtk_output.hpp"
#include "protocols/experiment_checks.hpp"
#include "protocols/run_cost.hpp"
#include "protocols/step_filling.hpp"

namespace rig_app {

void check_output_directory(const std::string& out_dir, bool force) {
  namespace fs = std::filesystem;
  if (out_dir.empty()) throw common::InputError("--out: an empty directory name");
  std::error_code ec;
  if (!fs::exists(out_dir, ec)) return;
  if (!fs::is_directory(out_dir, ec))
    throw common::InputError("--out " + out_dir + ": exists and is not a directory");
  bool holds = false;  // anything but the lock file of an earlier run
  for (const auto& entry : fs::directory_iterator(out_dir, ec)) holds |= entry.path().filename() != ".rig.lock";
  if (!force && holds)
    throw common::InputError("--out " + out_dir + ": the directory exists and holds results; choose another --out or add --force to overwrite");
}

double estimated_output_bytes(const protocols::Experiment& e) {
  // Measured: 298 for the default two paths, plus the record files the run
  // keeps while a realization runs (3 numbers per path and sample).
  constexpr double kBytesPerRow = 300.0 + 2 * 24.0;
  const double record = e.sensors.pre_record + e.step_count() * (e.pour_duration() + e.protocol.waiting_time);
  return e.realizations * record * e.sensors.sample_rate * kBytesPerRow * (e.sensors.paths.size() / 2.0);
}

void check_free_space(const std::string& out_dir, double bytes) {
  namespace fs = std::filesystem;
  fs::path p = fs::absolute(out_dir);
  while (!p.empty() && !fs::exists(p)) p = p.parent_path();
  std::error_code ec;
  // Where the directory would be made: writable, on a writable file system.
  struct statvfs fsinfo {};
  if (::statvfs(p.c_str(), &fsinfo) == 0 && (fsinfo.f_flag & ST_RDONLY))
    throw common::InputError("--out " + out_dir + ": " + p.string() + " is on a read-only file system");
  if (::access(p.c_str(), W_OK) != 0)
    throw common::InputError("--out " + out_dir + ": cannot write into " + p.string() + " (" + std::strerror(errno) + ")");
  const fs::space_info si = fs::space(p, ec);
  if (ec) return;  // cannot tell: go on
  if (static_cast<double>(si.available) < 1.1 * bytes) {
    char buf[256];
    std::snprintf(buf, sizeof buf, "--out %s: the acquisition files need about %.0f MB but only %.0f MB are free",
                  out_dir.c_str(), bytes / 1e6, si.available / 1e6);
    throw common::InputError(buf);
  }
}

namespace {

// Writes a file beside its target and renames it over it: a kill at any moment
// leaves the old file or the new one, never a torn one.
void write_file_atomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".partial";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    f << text;
    f.flush();
    if (!f) throw std::runtime_error("cannot write " + tmp + " (" + std::strerror(errno) + ")");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw std::runtime_error("cannot write " + path + ": " + ec.message());
}

std::string steps_csv(const std::vector<std::vector<protocols::StepResult>>& all) {
  std::string out =
      "realization,step,loaded_mass_kg,fill_height_m,h_over_d,wall_force_kg,base_force_kg,wall_force_norm,"
      "base_force_norm,dem_wall_force_kg,dem_base_force_kg,grains,release_height_m,quiet_at_s,skipped_s,"
      "check_wall_norm,check_base_norm,dem_steps,wall_seconds\n";
  char line[1024];
  for (const auto& r : all)
    for (const auto& s : r) {
      std::snprintf(line, sizeof line, "%d,%d,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.9g,%.9g,%d,%.6g,%.6g,%.6g,%.6g,%.6g,%lld,%.3f\n",
                    s.realization + 1, s.step, s.loaded_mass_kg, s.fill_height_m, s.h_over_d, s.wall_force_kg,
                    s.base_force_kg, s.wall_force_kg / s.loaded_mass_kg, s.base_force_kg / s.loaded_mass_kg,
                    s.dem_wall_force_kg, s.dem_base_force_kg, s.grains, s.release_height_m, s.quiet_at_s, s.skipped_s,
                    s.check_wall_norm, s.check_base_norm, s.dem_steps, s.wall_seconds);
      out += line;
    }
  return out;
}

// Mean and standard deviation over realizations, per step (the paper's error
// bars), over the steps every realization with results has completed.
std::string summary_csv(const std::vector<std::vector<protocols::StepResult>>& all_in) {
  std::vector<const std::vector<protocols::StepResult>*> all;
  for (const auto& r : all_in)
    if (!r.empty()) all.push_back(&r);
  std::string out =
      "step,realizations,loaded_mass_kg,h_over_d,wall_force_norm_mean,wall_force_norm_sd,base_force_norm_mean,"
      "base_force_norm_sd,dem_wall_force_norm_mean,dem_wall_force_norm_sd\n";
  if (all.empty()) return out;
  std::size_t complete = all[0]->size();
  for (const auto* r : all) complete = std::min(complete, r->size());
  char line[512];
  for (std::size_t s = 0; s < complete; ++s) {
    auto stats = [&](auto get) {
      double m = 0, m2 = 0;
      for (const auto* r : all) m += get((*r)[s]);
      m /= all.size();
      for (const auto* r : all) m2 += (get((*r)[s]) - m) * (get((*r)[s]) - m);
      return std::make_pair(m, all.size() > 1 ? std::sqrt(m2 / (all.size() - 1)) : 0.0);
    };
    const auto w = stats([](const protocols::StepResult& x) { return x.wall_force_kg / x.loaded_mass_kg; });
    const auto b = stats([](const protocols::StepResult& x) { return x.base_force_kg / x.loaded_mass_kg; });
    const auto dw = stats([](const protocols::StepResult& x) { return x.dem_wall_force_kg / x.loaded_mass_kg; });
    const auto m = stats([](const protocols::StepResult& x) { return x.loaded_mass_kg; });
    const auto h = stats([](const protocols::StepResult& x) { return x.h_over_d; });
    std::snprintf(line, sizeof line, "%zu,%zu,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g\n", s + 1, all.size(), m.first, h.first,
                  w.first, w.second, b.first, b.second, dw.first, dw.second);
    out += line;
  }
  return out;
}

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

}  // namespace

namespace {


std::size_t terminal_columns() {
  struct winsize w {};
  if (::ioctl(fileno(stderr), TIOCGWINSZ, &w) == 0 && w.ws_col >= 20) return w.ws_col;
  if (const char* c = std::getenv("COLUMNS"); c && std::atoi(c) >= 20) return static_cast<std::size_t>(std::atoi(c));
  return 80;
}

// One run writes into a directory at a time: the lock (flock on
// DIR/.rig.lock) lasts as long as the run, and a second run is refused.
class OutputLock {
 public:
  explicit OutputLock(const std::string& dir) {
    fd_ = ::open((dir + "/.rig.lock").c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw common::InputError("--out " + dir + ": cannot create its lock file (" + std::strerror(errno) + ")");
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      ::close(fd_);
      throw common::InputError("--out " + dir + ": another rig run is writing into it; wait for it to end or choose another --out");
    }
  }
  ~OutputLock() { ::close(fd_); }
  OutputLock(const OutputLock&) = delete;
  OutputLock& operator=(const OutputLock&) = delete;

 private:
  int fd_ = -1;
};

// What a run writes at the top of its directory: a forced run replaces all
// of it, so no realization of an earlier, larger run is left for rig compare.
void clear_previous_outputs(const std::string& dir) {
  namespace fs = std::filesystem;
  static const char* kFiles[] = {"steps.csv", "summary.csv", "experiment.yaml", "fig1b_trace.png", "fig1c_wall_force.png",
                                 "fig6_layers.png"};
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    bool ours = name.rfind("realization_", 0) == 0;
    for (const char* f : kFiles) ours |= name == f;
    if (ours) fs::remove_all(entry.path());
  }
}

}  // namespace

std::string clock_text(double seconds) {
  const long t = std::lround(std::max(0.0, seconds));
  char buf[40];
  if (t >= 48 * 3600)  // "536:37:14" reads as a clock, not as three weeks
    std::snprintf(buf, sizeof buf, "%ld d %ld h", t / 86400, t / 3600 % 24);
  else
    std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", t / 3600, t / 60 % 60, t % 60);
  return buf;
}

int run_experiment(const protocols::Experiment& e, const std::string& out_dir, int requested_threads, bool quiet, bool resume,
                   double checkpoint_seconds) {
  namespace fs = std::filesystem;
  // 0 = all cores (a resumed realization: as many as it was run with).
  const int threads = requested_threads > 0 ? requested_threads : omp_get_num_procs();
  const double bytes = estimated_output_bytes(e);
  if (!resume) check_free_space(out_dir, bytes);
  fs::create_directories(out_dir);
  const OutputLock lock(out_dir);
  if (!resume) clear_previous_outputs(out_dir);
  const std::string resolved = protocols::resolved_yaml(e);
  if (!resume) write_file_atomically(out_dir + "/experiment.yaml", resolved);
  const bool tty = !quiet && isatty(fileno(stderr));
  std::printf("experiment   %s (%s)\n", e.name.c_str(), e.source.c_str());
  std::printf("protocol     %d steps of %.4g kg (%d grains) at %.4g kg/s (%.3g s pour), %.4g s per step, mean of the last %.4g s\n",
              e.step_count(), e.step_mass(), static_cast<int>(std::llround(e.step_mass() / e.particle_mass())), e.flux(),
              e.pour_duration(), e.pour_duration() + e.protocol.waiting_time, e.protocol.averaging_window);
  std::printf("time step    %g s; %d realization(s); a team of %d thread(s)%s\n", protocols::experiment_timestep(e),
              e.realizations, threads, requested_threads <= 0 && threads > 1 ? ", run by one or all, as measured" : "");
  std::printf("outputs      %s (acquisition files about %.0f MB)\n", out_dir.c_str(), bytes / 1e6);
  {
    const auto& sc = e.shortcuts;
    std::string on;
    if (sc.quiet_fast_forward) on += sc.check_fast_forward ? " quiet-window check (integrated)," : " quiet-window fast-forward,";
    if (sc.dem.sleeping) on += " sleeping grains,";
    if (sc.dem.sleeping && sc.deep_bed_depth > 0) on += " deep-bed rest during the pour,";
    if (sc.dem.ballistic) on += " ballistic flight,";
    if (sc.dem.adaptive_timestep) on += " adaptive time step,";
    if (on.empty()) on = " none (brute force),";
    on.pop_back();
    std::printf("shortcuts   %s\n", on.c_str());
  }
  std::vector<std::vector<protocols::StepResult>> all(e.realizations);
  const auto t0 = std::chrono::steady_clock::now();
  // Ctrl-C or SIGTERM: finish the current DEM step and exit 130; every
  // completed step is already written.
  std::signal(SIGINT, [](int) { protocols::request_stop(); });
  std::signal(SIGTERM, [](int) { protocols::request_stop(); });
  bool interrupted = false;
  auto last_line = t0 - std::chrono::minutes(2);  // the first line at once, then (off a terminal) one a minute
  // The expected run time on this machine (the cost model, scaled by a cached
  // speed probe), for the time to go until the run's own pace is known.

  // The share of the run done, weighted by what each step costs (later steps
  // integrate a deeper bed: protocols::estimate_run_cost), so the time to go
  // does not shrink with a step count that grows cheap steps first.
  const protocols::RunCost cost = protocols::estimate_run_cost(e);
  const double expected_seconds = cost.seconds * e.realizations * cached_machine_speed_ratio();
  const double step_time = e.pour_duration() + e.protocol.waiting_time;
  auto done_fraction = [&](int realization, const protocols::ProgressInfo& p) {
    if (!(cost.seconds > 0.0)) return (realization + p.sim_time / p.sim_end) / e.realizations;
    double spent = 0.0;
    for (int s = 0; s + 1 < p.step && s < static_cast<int>(cost.step_seconds.size()); ++s) spent += cost.step_seconds[s];
    if (p.step >= 1 && p.step <= static_cast<int>(cost.step_seconds.size())) {
      // Within a step the DEM runs through the pour and the settling after it (then the quiet window is skipped).
      const double into = p.sim_time - (p.step - 1) * step_time;
      spent += cost.step_seconds[p.step - 1] * std::clamp(into / (e.pour_duration() + 0.8), 0.0, 1.0);
    }
    return (realization + spent / cost.seconds) / e.realizations;
  };
  for (int k = 0; k < e.realizations && !interrupted; ++k) {
    auto progress = [&](const protocols::ProgressInfo& p) {
      if (quiet) return;
      const auto now = std::chrono::steady_clock::now();
      const double el = std::chrono::duration<double>(now - t0).count();
      // Not on a terminal: a plain line a minute, so a log shows the run is alive.
      if (!tty && std::chrono::duration<double>(now - last_line).count() < 60.0) return;
      last_line = now;
      const double done = done_fraction(k, p);
      // The run's own pace once it has run a while and done a little; before, the cost model's.
      const bool paced = el > 30.0 && done > 0.02;
      const std::string eta = paced ? clock_text(el * (1.0 - done) / done)
                                    : expected_seconds > 0.0 ? clock_text(std::max(0.0, expected_seconds * (1.0 - done))) : "?";
      const char* estimating = paced ? "" : " (estimating)";
      char line[320];
      std::snprintf(line, sizeof line,
                    "realization %d/%d, step %d/%d, %s elapsed, about %s to go%s; t %.2f of %.2f s, %.0f grains (%.0f asleep, "
                    "%.0f in flight), dt %.2g s, %d/%d threads",
                    k + 1, e.realizations, p.step, p.steps, clock_text(el).c_str(), eta.c_str(), estimating, p.sim_time, p.sim_end, p.grains,
                    p.asleep, p.ballistic, p.timestep, p.workers, p.team);
      if (tty) {
        // One line, cut to the terminal's width, so it updates in place instead of wrapping.
        std::string text = line;
        const std::size_t width = terminal_columns();
        if (text.size() + 3 > width) {
          // A narrow terminal keeps what matters: the step, the time spent and the time to go.
          char brief[200];
          std::snprintf(brief, sizeof brief, "realization %d/%d, step %d/%d, %s elapsed, about %s to go%s", k + 1, e.realizations,
                        p.step, p.steps, clock_text(el).c_str(), eta.c_str(), estimating);
          text = brief;
        }
        if (text.size() + 3 > width) text = text.substr(0, width > 6 ? width - 6 : 0) + "...";
        text.resize(width - 1, ' ');
        std::fprintf(stderr, "\r%s", text.c_str());
      } else {
        std::printf("  %s\n", line);
      }
      if (std::getenv("RIG_PROGRESS_LOG")) std::fprintf(stderr, " sleeps %.0f wakes %.0f\n", p.sleeps, p.wakes);
    };
    const std::string dir = out_dir + "/realization_" + std::to_string(k + 1);
    const std::string checkpoint = dir + "/checkpoint.h5";
    fs::create_directories(dir);
    if (e.snapshot_interval > 0) fs::create_directories(dir + "/snapshots");
    protocols::RealizationControl control;
    control.progress = progress;
    // Without -j the threads that run the team are chosen by measurement
    // (a busy machine never makes the run slower than one thread); the
    // results are the team's either way.
    control.choose_workers = requested_threads <= 0;
    control.record_dir = dir;  // the load paths' record on disk: memory does not grow with the record
    if (e.snapshot_interval > 0) control.snapshot_dir = dir + "/snapshots";
    common::StateArchive state;
    int realization_threads = threads;
    if (resume && fs::exists(checkpoint)) {
      std::map<std::string, std::string> attrs;
      state = formats::read_checkpoint(checkpoint, &attrs);
      // The first line names the file it was resolved from.
      auto body = [](const std::string& t) { return t.substr(std::min(t.size(), t.find('\n'))); };
      if (body(attrs["experiment"]) != body(resolved))
        throw common::InputError(checkpoint + ": the checkpoint is of another experiment than " + out_dir + "/experiment.yaml");
      const int saved_threads = state.get_value<std::int32_t>("protocol/threads");
      if (requested_threads <= 0) realization_threads = saved_threads;
      if (saved_threads != realization_threads)
        std::fprintf(stderr, "rig: note: realization %d was run with %d thread(s) and continues with %d: the result is "
                             "valid but not bit-identical to an uninterrupted run\n", k + 1, saved_threads, realization_threads);
      all[k] = protocols::checkpoint_steps(state);
      if (static_cast<int>(all[k].size()) >= e.step_count()) {
        std::printf("  realization %d: complete in the checkpoint (%zu steps)\n", k + 1, all[k].size());
        rig::Acquisition::remove_record_files(dir, e.sensors);
        continue;
      }
      std::printf("  realization %d: resuming %s step %zu\n", k + 1, protocols::checkpoint_inside_step(state) ? "inside" : "after",
                  all[k].size() + (protocols::checkpoint_inside_step(state) ? 1 : 0));
      control.resume = &state;
    }
    // After every step: the acquisition files, run.h5, steps.csv and
    // summary.csv for what is complete, then the checkpoint (so a checkpoint
    // of step n implies step n's outputs are on disk). Each file is written
    // beside its target and renamed over it.
    control.on_step = [&](const common::StateArchive& st, const protocols::RealizationResult& r) {
      const std::string partial = dir + "/.partial";
      fs::create_directories(partial);
      formats::write_run_files(partial, r.acquisition_spec, r.acquisition, resolved, r.timestep);
      for (const auto& f : fs::directory_iterator(partial)) fs::rename(f.path(), dir + "/" + f.path().filename().string());
      fs::remove(partial);
      all[k] = r.steps;
      write_file_atomically(out_dir + "/steps.csv", steps_csv(all));
      write_file_atomically(out_dir + "/summary.csv", summary_csv(all));
      formats::write_checkpoint(checkpoint, st, {{"creator", "rig run"}, {"experiment", resolved},
                                             {"realization", std::to_string(k + 1)},
                                             {"steps_completed", std::to_string(r.steps.size())}});
      if (tty) std::fprintf(stderr, "\n");
      print_step(e, r.steps.back());
    };
    // A numerical failure: the state at that moment (HDF5 and a ParaView
    // frame) and the diagnostics beside the outputs; the checkpoint of the
    // last completed step stays the one to restart from.
    control.on_failure = [&](const common::StateArchive& st, const sim::DemSystem& sys, const std::string& message) {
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
    };
    // Inside a long step: a checkpoint every checkpoint_seconds of run time,
    // and one when Ctrl-C or SIGTERM stops the run.
    control.checkpoint_seconds = checkpoint_seconds;
    control.on_checkpoint = [&](const common::StateArchive& st) {
      formats::write_checkpoint(checkpoint, st, {{"creator", "rig run"}, {"experiment", resolved},
                                             {"realization", std::to_string(k + 1)},
                                             {"steps_completed", std::to_string(protocols::checkpoint_steps(st).size())},
                                             {"inside_step", "yes"}});
    };
    const protocols::RealizationResult r = protocols::run_realization(e, k, realization_threads, control);
    if (tty) std::fprintf(stderr, "\n");
    interrupted = r.interrupted;
    if (!interrupted && static_cast<int>(r.steps.size()) >= e.step_count())
      rig::Acquisition::remove_record_files(dir, r.acquisition_spec);
    if (!r.steps.empty()) std::printf("  time step used: %.3g to %.3g s\n", r.min_timestep_used, r.max_timestep_used);
  }
  write_file_atomically(out_dir + "/steps.csv", steps_csv(all));
  write_file_atomically(out_dir + "/summary.csv", summary_csv(all));
  bool any = false;
  for (const auto& r : all) any = any || !r.empty();
  if (!any) {
    bool checkpointed = false;
    for (int k = 0; k < e.realizations; ++k)
      checkpointed |= fs::exists(out_dir + "/realization_" + std::to_string(k + 1) + "/checkpoint.h5");
    std::fprintf(stderr, "rig: interrupted before the first step was complete; nothing to summarise yet%s%s\n",
                 checkpointed ? ". Continue with: rig run --resume " : "", checkpointed ? out_dir.c_str() : "");
    return 130;
  }
  std::printf("wrote %s/experiment.yaml, steps.csv, summary.csv and realization_*/ (acquisition.lvm, acquisition.csv, "
              "truth.csv, run.h5)\n", out_dir.c_str());
  {
    // Peak resident memory of the emulation itself (before the plotting child).
    struct rusage ru{};
    getrusage(RUSAGE_SELF, &ru);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("run time %.1f s, peak resident memory %.1f MB\n", wall, ru.ru_maxrss / 1024.0);
  }
  // Pictures through matplotlib (Debian's python3-matplotlib, installed by scripts/setup).
  const std::string script = std::string(RIG_SOURCE_DIR) + "/scripts/plot_run.py";
  if (fs::exists(script)) {
    const std::string cmd = "/usr/bin/python3 '" + script + "' '" + out_dir + "'";
    if (std::system(cmd.c_str()) != 0) std::fprintf(stderr, "rig: note: the pictures could not be drawn (%s)\n", cmd.c_str());
  }
  if (interrupted) {
    std::fprintf(stderr, "rig: interrupted; the outputs hold every completed step. Continue with: rig run --resume %s\n",
                 out_dir.c_str());
    return 130;
  }
  return 0;
}

}  // namespace rig_app
