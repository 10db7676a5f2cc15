#include "protocols/step_filling.hpp"

#include <chrono>
#include <cmath>
#include <csignal>

#include "common/units.hpp"
#include "protocols/realization.hpp"
#include "rig/bed_surface.hpp"

namespace protocols {

namespace {
volatile std::sig_atomic_t g_stop = 0;
}  // namespace

void request_stop() { g_stop = 1; }
bool stop_requested() { return g_stop != 0; }

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// The acquisition's record of the completed steps and each step's values from
// it (the gauges' and the DEM's window means).
void summarise(RealizationResult& out, const rig::Acquisition& acq, bool check_fast_forward) {
  const rig::AcquisitionSpec& acq_spec = acq.spec();
  out.acquisition = acq.finish();
  out.acquisition.steps.resize(std::min(out.acquisition.steps.size(), out.steps.size()));
  // Step values from the acquisition: the gauges' and the DEM's window means.
  for (std::size_t k = 0; k < out.steps.size() && k < out.acquisition.steps.size(); ++k) {
    const auto& st = out.acquisition.steps[k];
    // The first path on each of the rig's walls is the one steps.csv reports.
    bool tube_seen = false, base_seen = false;
    for (std::size_t q = 0; q < acq_spec.paths.size(); ++q) {
      const rig::PathRole role = acq_spec.paths[q].path.role();
      if (role == rig::PathRole::Tube && !tube_seen) {
        tube_seen = true;
        out.steps[k].wall_force_kg = st.lab_mean_kg[q];
        out.steps[k].dem_wall_force_kg = st.truth_mean_kg[q];
      } else if (role == rig::PathRole::Base && !base_seen) {
        base_seen = true;
        out.steps[k].base_force_kg = st.lab_mean_kg[q];
        out.steps[k].dem_base_force_kg = st.truth_mean_kg[q];
      }
    }
    StepResult& sr = out.steps[k];
    if (sr.quiet_at_s >= 0.0 && check_fast_forward) {
      const double mg = sr.loaded_mass_kg;  // forces in kg here
      sr.check_wall_norm = (sr.check_wall_norm / common::kGravity - sr.dem_wall_force_kg) / mg;
      sr.check_base_norm = (-sr.check_base_norm / common::kGravity - sr.dem_base_force_kg) / mg;
    }
  }
}

// A filling step's phases: grains still to come from the hopper (pour); all
// in, the bed settling, and possibly found at rest and fast-forwarded
// (settle); the step's last averaging_window, whose mean the acquisition takes
// as the step's value (average).
enum class Phase { pour, settle, average };

// One filling step of a realization, from its start or from a cursor saved
// inside it.
class FillingStep {
 public:
  FillingStep(Realization& r, int k, const RealizationControl& control, const StepCursor& resume)
      : r_(r), e_(r.e), sys_(r.sys), control_(control), k_(k), t_end_((k + 1) * r.step_time),
        window_start_(t_end_ - r.e.protocol.averaging_window), pour_(r.e, r.hopper, k, release_height(r, resume, k), r.sys, r.rng),
        quiet_(r.e.shortcuts, r.sys), t0_(Clock::now()), steps_t0_(r.out.dem_steps) {
    sr_.realization = r.index;
    sr_.step = k + 1;
    sr_.release_height_m = pour_.release_height();
    const double deep = e_.shortcuts.dem.sleeping ? e_.shortcuts.deep_bed_depth : 0.0;
    if (resume.step == k) {
      // Inside this step: its state as it was, and the random stream after
      // its draws (not after the fresh start's above).
      sr_ = resume.result;
      pour_.state = resume.pour;
      quiet_.state = resume.quiet;
      seconds_before_ = resume.seconds_before;
      steps_t0_ = resume.steps_t0;
      r_.rng = resume.rng;
    } else if (deep > 0.0) {
      // Deep-bed rest: the bed deeper than deep_bed_depth below the surface
      // ignores wake requests until the step's grains have fallen.
      sys_.set_wake_floor(highest_grain_top(sys_.particles()) - deep);
    }
  }

  // Runs the step to its end, or to a stop request (then false).
  bool run() {
    const double dt = r_.out.timestep;
    const bool detect = e_.shortcuts.quiet_fast_forward || e_.shortcuts.check_fast_forward;
    Clock::time_point last_checkpoint = Clock::now();
    while (sys_.time() < t_end_ - 0.5 * dt) {
      if (!pour_.all_added()) pour_.add_due_grains(sys_, r_.rng);
      const Phase phase = !pour_.all_added() ? Phase::pour : sys_.time() < window_start_ ? Phase::settle : Phase::average;
      if (deep_bed_resting() && (pour_.fallen(sys_) || sys_.time() >= window_start_)) {
        // The pour is over (or the averaging window begins): the whole bed
        // wakes and takes the new load; wake requests dropped under the floor
        // (a contact let go, a light new contact) are not raised again.
        sys_.set_wake_floor(-1e300);
        sys_.wake_all();
      }
      advance();
      if (detect && phase != Phase::pour && !deep_bed_resting() &&
          quiet_.sample(sys_, (r_.loaded_mass + pour_.state.poured_mass) * common::kGravity))
        bed_at_rest();
      report();
      if ((r_.out.dem_steps & 1023) == 0) {
        sys_.check_finite();
        if (stop_requested()) {
          checkpoint();  // a resume continues from here
          return false;
        }
        if (control_.checkpoint_seconds > 0 && seconds_since(last_checkpoint) >= control_.checkpoint_seconds) {
          checkpoint();
          last_checkpoint = Clock::now();
        }
      }
    }
    return true;
  }

  // The completed step into the realization's record and totals.
  void finish() {
    r_.acq.end_fill_step(k_);
    r_.total += pour_.state.poured;
    r_.loaded_mass += pour_.state.poured_mass;
    sr_.dem_steps = r_.out.dem_steps - steps_t0_;
    sr_.wall_seconds = seconds_before_ + seconds_since(t0_);
    if (quiet_.state.found && e_.shortcuts.check_fast_forward) {
      // Frozen values against the integrated window means (summarise takes the difference).
      sr_.check_wall_norm = quiet_.state.frozen[0];
      sr_.check_base_norm = quiet_.state.frozen[1];
    }
    sr_.grains = pour_.state.poured;
    sr_.loaded_mass_kg = r_.loaded_mass;
    sr_.fill_height_m = rig::bed_surface_height(sys_.particles(), 0.5 * e_.tube.tube_diameter);
    sr_.h_over_d = sr_.fill_height_m / e_.particle_diameter;
    r_.out.steps.push_back(sr_);
  }

 private:
  // The release: from a height above the base, or above the bed's surface
  // at the step's start; held at the tube's top (experiment_warnings says
  // from which step). Inside a step, the height the step began with.
  static double release_height(const Realization& r, const StepCursor& resume, int k) {
    if (resume.step == k) return resume.result.release_height_m;
    const Experiment& e = r.e;
    const double radius = 0.5 * e.particle_diameter;
    double z = e.protocol.release_height - radius;
    if (e.protocol.pour_height_above_surface)
      z = rig::bed_surface_height(r.sys.particles(), 0.5 * e.tube.tube_diameter) + *e.protocol.pour_height_above_surface + radius;
    return std::min(z, r.tube_top - radius);
  }

  bool deep_bed_resting() const { return sys_.wake_floor() > -1e300; }

  // One DEM step through the rig: the acquisition records its forces and the
  // hanging tube moves under them.
  void advance() {
    sys_.step();
    r_.acq.after_dem_step(sys_);
    if (r_.hanging) r_.hanging->after_dem_step(sys_);
    ++r_.out.dem_steps;
    r_.out.max_timestep_used = std::max(r_.out.max_timestep_used, sys_.last_timestep());
    r_.out.min_timestep_used = std::min(r_.out.min_timestep_used, sys_.last_timestep());
  }

  // Quiet confirmed: unless in check mode, the rig and sensors record the rest
  // of the window from the frozen forces and the DEM clock jumps to its end.
  void bed_at_rest() {
    sr_.quiet_at_s = sys_.time() - k_ * r_.step_time;
    if (!e_.shortcuts.quiet_fast_forward || e_.shortcuts.check_fast_forward) return;
    const double rest = t_end_ - sys_.time();
    r_.acq.hold(sys_, rest);
    if (r_.hanging) r_.hanging->hold(sys_, rest);
    // Snapshots due while the bed rests show it as it is now.
    for (bool first = true; r_.vtk && r_.next_snapshot <= t_end_; r_.next_snapshot += e_.snapshot_interval, first = false) {
      if (first) r_.vtk->write_frame(sys_, r_.clock(std::max(r_.next_snapshot, sys_.time())));
      else r_.vtk->repeat_frame(r_.clock(r_.next_snapshot));
    }
    sys_.skip_time(rest);
    sr_.skipped_s = rest;
  }

  // Snapshots, pictures and the progress line when due.
  void report() {
    if (r_.vtk && sys_.time() >= r_.next_snapshot) {
      r_.vtk->write_frame(sys_, r_.clock(sys_.time()));
      r_.next_snapshot += e_.snapshot_interval;
    }
    if (control_.on_frame && control_.frame_interval > 0 && sys_.time() >= r_.next_frame) {
      control_.on_frame(sys_);
      r_.next_frame = (std::floor(sys_.time() / control_.frame_interval) + 1.0) * control_.frame_interval;
    }
    if (control_.progress && (r_.out.dem_steps % 20000) == 0) {
      const sim::StepDiagnostics& dg = sys_.diagnostics();
      const int steps = e_.step_count();
      control_.progress({r_.index, k_ + 1, steps, sys_.time(), steps * r_.step_time, static_cast<double>(r_.total + pour_.state.poured),
                         static_cast<double>(dg.asleep), static_cast<double>(dg.ballistic), sys_.last_timestep(),
                         static_cast<double>(dg.sleeps), static_cast<double>(dg.wakes), sys_.team_threads(), sys_.workers()});
    }
  }

  // A checkpoint inside the step: the realization's state and this step's place.
  void checkpoint() const {
    if (!control_.on_checkpoint) return;
    StepCursor c;
    c.step = k_;
    c.result = sr_;
    c.pour = pour_.state;
    c.quiet = quiet_.state;
    c.seconds_before = seconds_before_ + seconds_since(t0_);
    c.steps_t0 = steps_t0_;
    c.rng = r_.rng;
    control_.on_checkpoint(r_.save(c));
  }

  Realization& r_;
  const Experiment& e_;
  sim::DemSystem& sys_;
  const RealizationControl& control_;
  const int k_;
  const double t_end_, window_start_;
  StepPour pour_;
  QuietDetector quiet_;
  StepResult sr_;
  Clock::time_point t0_;
  double seconds_before_ = 0.0;
  long long steps_t0_;
};

}  // namespace

RealizationResult run_realization(const Experiment& e, int realization, int threads,
                                  const std::function<void(const ProgressInfo&)>& progress,
                                  const std::string& snapshot_dir) {
  RealizationControl c;
  c.progress = progress;
  c.snapshot_dir = snapshot_dir;
  return run_realization(e, realization, threads, c);
}

std::vector<StepResult> checkpoint_steps(const common::StateArchive& state) {
  std::vector<StepResult> steps;
  state.get("protocol/results", steps);
  return steps;
}

bool checkpoint_inside_step(const common::StateArchive& state) { return state.has(kStepCursorKey) || state.has("protocol/cursor"); }

RealizationResult run_realization(const Experiment& e, int index, int threads, const RealizationControl& control) {
  Realization r(e, index, threads, control);
  StepCursor cursor;
  const int first_step = control.resume ? r.load(*control.resume, cursor) : 0;
  try {
    for (int k = first_step; k < e.step_count(); ++k) {
      if (stop_requested()) {
        r.out.interrupted = true;  // asked between steps: the next one does not begin
        break;
      }
      FillingStep step(r, k, control, cursor);
      if (!step.run()) {
        r.out.interrupted = true;  // this step is incomplete: not reported
        break;
      }
      step.finish();
      if (control.on_step) {
        common::StateArchive state = r.save(k + 1);
        RealizationResult so_far = r.out;
        summarise(so_far, r.acq, e.shortcuts.check_fast_forward);
        state.put("protocol/results", so_far.steps);  // with the window means
        r.results_so_far = so_far.steps;
        control.on_step(state, so_far);
      }
    }
  } catch (const sim::SimulationError& err) {
    if (control.on_failure) {
      common::StateArchive state;
      r.sys.save_state(state, "dem/");
      control.on_failure(state, r.sys, err.what());
    }
    throw;
  }
  if (!r.out.interrupted) r.acq.end_record(r.sys.last_timestep());
  summarise(r.out, r.acq, e.shortcuts.check_fast_forward);
  return std::move(r.out);
}

}  // namespace protocols
