#include "protocols/step_filling.hpp"

#include <chrono>
#include <cmath>
#include <csignal>
#include <optional>
#include <sstream>
#include <tuple>

#include "rig/bed_surface.hpp"
#include "rig/hanging_tube.hpp"
#include "sensors/random.hpp"
#include "sim/dem_system.hpp"
#include "sim/timestep.hpp"
#include "sim/vtk_output.hpp"
#include "sim/yaml_input.hpp"

namespace protocols {

namespace {
volatile std::sig_atomic_t g_stop = 0;
}  // namespace

void request_stop() { g_stop = 1; }
bool stop_requested() { return g_stop != 0; }

namespace {

// The top of the highest grain (0 for an empty tube): how far the bed reaches,
// for waking and for the fall time (the fill height is rig::bed_surface_height).
double highest_grain_top(const sim::ParticleArrays& p) {
  double h = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) h = std::max(h, p.z[i] + p.radius[i]);
  return h;
}

// The bound for the experiment's smallest grain at the largest release speed.
sim::TimestepBound experiment_bound(const Experiment& e) {
  const int pm = e.materials.find(e.particle_material);
  const std::vector<int> walls = {e.materials.find(e.tube.tube_contact_material()), e.materials.find(e.tube.base_material)};
  const double drop = e.protocol.pour_height_above_surface ? std::max(*e.protocol.pour_height_above_surface, e.protocol.release_height)
                                                           : e.protocol.release_height;
  const double v = std::sqrt(2 * 9.81 * drop) + HopperStream(e.hopper, e.particle_diameter, e.flux(), e.protocol.radial_velocity).largest_speed();
  const double smallest = 0.5 * (e.particle_diameter - 2.0 * e.particle_diameter_sd);
  return sim::timestep_bound(e.materials, {{pm, smallest}}, walls, v);
}

// Where a realization stands inside a filling step: everything the step's loop
// keeps besides the DEM, acquisition and random stream (for a checkpoint
// taken in the middle of a step).
struct StepCursor {
  std::int32_t step = -1;  // 0-based; -1: at a step boundary
  StepResult result;
  double next_arrival = 0.0, poured_mass = 0.0, next_sample = 0.0, quiet_since = -1.0;
  double f_lo[2] = {0, 0}, f_hi[2] = {0, 0}, frozen[2] = {0, 0};
  double seconds_before = 0.0;  // run time of this step before the checkpoint
  std::int64_t steps_t0 = 0;
  std::int32_t poured = 0;
  double last_added = 0.0;  // DEM time of the step's latest grain
  double fall_time = 0.0;   // release to surface at the step's start (deep-bed rest)
  bool frozen_taken = false;
  sensors::Xoshiro256 rng{0};
};

// "SOURCE: KEY: VALUE s VERB the stable bound B s (set by the ...)": one
// wording for the refusal of a fixed step and the warning on an adaptive cap.
std::string beyond_bound(const Experiment& e, const char* key, double value, const char* verb,
                         const sim::TimestepBound& b) {
  std::ostringstream os;
  os << e.source << ": " << key << ": " << value << " s " << verb << " the stable bound " << b.stable
     << " s (set by the " << b.limiting << ")";
  return os.str();
}

}  // namespace

double experiment_stable_timestep(const Experiment& e) { return experiment_bound(e).stable; }

std::vector<std::string> experiment_warnings(const Experiment& e) {
  std::vector<std::string> out;
  const sim::TimestepBound b = experiment_bound(e);
  const double cap = e.shortcuts.dem.max_timestep;
  if (e.shortcuts.dem.adaptive_timestep && cap > b.stable) {
    // Allowed on purpose (the benchmark measures it), but then only the
    // adaptive step's oscillation and Hertz bounds keep the run stable.
    out.push_back(beyond_bound(e, "shortcuts.max_timestep", cap, "is above", b) +
                  "; the adaptive step may then exceed the bound, kept stable only by "
                  "shortcuts.oscillation_fraction and shortcuts.hertz_fraction; 0 means the stable bound");
  }
  // SI units throughout: a tube or a grain measured in millimetres by mistake
  // validates (its numbers are consistent), so a size no rig has is said.
  for (const auto& [key, value, largest] : {std::tuple<const char*, double, double>{"tube.diameter", e.tube.tube_diameter, 0.5},
                                            {"tube.length", e.tube.tube_length, 5.0},
                                            {"particles.diameter", e.particle_diameter, 0.05}})
    if (value > largest) {
      std::ostringstream os;
      os << e.source << ": " << key << ": " << value << " m is larger than any such rig (" << largest
         << " m); lengths are in metres (millimetres by mistake?)";
      out.push_back(os.str());
    }
  if (e.protocol.pour_height_above_surface) {
    // The surface before each pour at a packing of 0.6 (about where the
    // paper's beds settle): where the release would rise above the tube.
    const double area = 0.25 * M_PI * e.tube.tube_diameter * e.tube.tube_diameter;
    const double density = e.materials.material(e.materials.find(e.particle_material)).density;
    const double per_step = e.step_mass() / (0.6 * density * area), h = *e.protocol.pour_height_above_surface;
    const double top = e.tube.gap + e.tube.tube_length - e.particle_diameter;
    for (int k = 0; k < e.step_count(); ++k)
      if (k * per_step + h > top) {
        std::ostringstream os;
        os << e.source << ": protocol.pour_height_above_surface: " << h << " m above the surface cannot be kept from step " << k + 1
           << " of " << e.step_count() << " (the surface then near " << k * per_step << " m at a packing of 0.6): the release is held "
           << "at the tube's top (" << top << " m), so the drop shrinks; steps.csv gives each step's release_height_m. A longer "
           << "tube.length keeps it";
        out.push_back(os.str());
        break;
      }
  }
  return out;
}

double experiment_timestep(const Experiment& e) {
  const sim::TimestepBound b = experiment_bound(e);
  if (e.timestep && *e.timestep > b.stable) {
    throw sim::InputError(beyond_bound(e, "numerics.timestep", *e.timestep, "exceeds", b));
  }
  return e.timestep ? *e.timestep : b.recommended;
}

// The acquisition's record of the completed steps and each step's values from
// it (the gauges' and the DEM's window means).
void summarise(RealizationResult& out, const rig::Acquisition& acq, bool check_fast_forward) {
  const rig::AcquisitionSpec& acq_spec = acq.spec();
  out.acquisition = acq.finish();
  out.acquisition.steps.resize(std::min(out.acquisition.steps.size(), out.steps.size()));
  // Step values from the acquisition: the gauges' and the DEM's window means.
  for (std::size_t k = 0; k < out.steps.size() && k < out.acquisition.steps.size(); ++k) {
    const auto& st = out.acquisition.steps[k];
    for (std::size_t q = 0; q < acq_spec.paths.size(); ++q) {
      if (acq_spec.paths[q].path.name == "wall") {
        out.steps[k].wall_force_kg = st.lab_mean_kg[q];
        out.steps[k].dem_wall_force_kg = st.truth_mean_kg[q];
      } else if (acq_spec.paths[q].path.name == "base") {
        out.steps[k].base_force_kg = st.lab_mean_kg[q];
        out.steps[k].dem_base_force_kg = st.truth_mean_kg[q];
      }
    }
    StepResult& sr = out.steps[k];
    if (sr.quiet_at_s >= 0.0 && check_fast_forward) {
      const double mg = sr.loaded_mass_kg;  // forces in kg here
      sr.check_wall_norm = (sr.check_wall_norm / sensors::kStandardGravity - sr.dem_wall_force_kg) / mg;
      sr.check_base_norm = (-sr.check_base_norm / sensors::kStandardGravity - sr.dem_base_force_kg) / mg;
    }
  }
}

RealizationResult run_realization(const Experiment& e, int realization, int threads,
                                  const std::function<void(const ProgressInfo&)>& progress,
                                  const std::string& snapshot_dir) {
  RealizationControl c;
  c.progress = progress;
  c.snapshot_dir = snapshot_dir;
  return run_realization(e, realization, threads, c);
}

std::vector<StepResult> checkpoint_steps(const sim::StateArchive& state) {
  std::vector<StepResult> steps;
  state.get("protocol/results", steps);
  return steps;
}

RealizationResult run_realization(const Experiment& e, int realization, int threads, const RealizationControl& control) {
  const auto& progress = control.progress;
  const std::string& snapshot_dir = control.snapshot_dir;
  RealizationResult out;
  const double dt = experiment_timestep(e);
  out.timestep = dt;
  sim::SimulationSettings set;
  set.timestep = dt;
  set.gravity = {0, 0, -9.81};
  set.law = e.law;
  set.threads = threads;
  set.choose_workers = control.choose_workers;
  // The rule of every run, from the grains to come (an empty system has none to measure).
  set.skin = sim::automatic_skin(e.largest_particle_diameter());
  set.max_overlap_ratio = e.max_overlap;
  set.energy_tolerance = e.energy_tolerance;
  set.min_grains_per_thread = 1000;  // measured: 2 threads pay off from about 2000 grains
  set.sort_every = 20;               // poured grains arrive in time order, not in space order
  set.shortcuts = e.shortcuts.dem;
  if (set.shortcuts.max_timestep <= 0.0) set.shortcuts.max_timestep = experiment_stable_timestep(e);
  out.max_timestep_used = 0.0;
  out.min_timestep_used = 1e300;
  sim::DemSystem sys(e.materials, set);
  const double d = e.particle_diameter, r = 0.5 * d;
  std::vector<sim::Wall> walls = rig::rig_walls(e.tube, e.materials);
  const int layers = static_cast<int>(std::ceil((e.tube.gap + e.tube.tube_length) / d));
  for (auto& w : walls)
    if (w.name == "tube") w.enable_height_bins(0.0, d, layers);
  for (const auto& w : walls) sys.add_wall(w);
  {
    // The tube with a margin of one grain: beyond it a grain has passed through a wall.
    const double R = 0.5 * e.tube.tube_diameter + d, top_z = e.tube.gap + e.tube.tube_length + 0.5 + d;
    sys.set_domain({-R, -R, -d}, {R, R, top_z});
  }

  // Step windows, known in advance: pour, then wait; the value is the mean
  // over the last `averaging_window` of the step.
  const double pour = e.pour_duration(), step_time = pour + e.protocol.waiting_time;
  rig::AcquisitionSpec acq_spec = e.sensors;
  acq_spec.realization = static_cast<std::uint64_t>(realization);
  acq_spec.layers = {"tube", d, layers};
  acq_spec.steps.clear();
  const int steps = e.step_count();
  for (int k = 0; k < steps; ++k)
    acq_spec.steps.push_back({k * step_time, (k + 1) * step_time - e.protocol.averaging_window, (k + 1) * step_time});
  rig::Acquisition acq(acq_spec, sys);
  if (!control.record_dir.empty()) acq.record_to(control.record_dir, control.resume != nullptr);
  out.acquisition_spec = acq_spec;

  sensors::Xoshiro256 rng = sensors::Xoshiro256::stream(e.seed, static_cast<std::uint64_t>(realization), 1u << 20);
  const int material = e.materials.find(e.particle_material);
  const double m_p = e.particle_mass();
  const int grains_per_step = std::max(1, static_cast<int>(std::llround(e.step_mass() / m_p)));
  const double rate = e.flux() / m_p;  // grains per second
  const HopperStream hopper(e.hopper, e.particle_diameter, e.flux(), e.protocol.radial_velocity);
  const double top = e.tube.gap + e.tube.tube_length;
  int total = 0;
  double loaded_mass = 0.0;
  // The tube on its wall mount (tube.hanging): wall 1 of rig_walls, the wall path's mount.
  std::optional<rig::HangingTube> hanging;
  if (e.tube.hanging)
    for (const rig::PathSensors& ps : acq_spec.paths)
      if (ps.path.name == "wall") hanging.emplace(sys, 1, ps.path.mount);
  if (e.tube.hanging && !hanging) throw sim::InputError(e.source + ": tube.hanging needs a sensors path named wall (its mount)");
  std::optional<sim::VtkSeries> vtk;
  double next_snapshot = 0.0;
  // Snapshots are listed on the acquisition's clock (the record starts
  // pre_record before the DEM), as the lab's files are.
  auto clock = [&](double dem_time) { return e.sensors.pre_record + dem_time; };
  double next_frame = 0.0;
  if (!snapshot_dir.empty() && e.snapshot_interval > 0) {
    vtk.emplace(snapshot_dir, "grains");
    vtk->write_walls(sys, 0.5 * e.tube.tube_diameter, 0.0, top);
  }
  // The protocol's own state at a step boundary; with the DEM's and the
  // acquisition's it is everything the next step depends on.
  auto save_state = [&](int next_step) {
    sim::StateArchive a;
    sys.save_state(a, "dem/");
    acq.save(a, "acquisition/");
    a.put_value("protocol/next_step", static_cast<std::int32_t>(next_step));
    a.put_value("protocol/total", static_cast<std::int32_t>(total));
    a.put("protocol/sums", std::vector<double>{loaded_mass, next_snapshot, out.max_timestep_used, out.min_timestep_used});
    a.put_value("protocol/dem_steps", static_cast<std::int64_t>(out.dem_steps));
    a.put_value("protocol/rng", rng);
    a.put("protocol/steps", out.steps);
    a.put("protocol/snapshot_times", vtk ? vtk->times() : std::vector<double>{});
    a.put("protocol/snapshot_files", vtk ? vtk->entry_files() : std::vector<double>{});
    if (hanging) a.put("protocol/hanging_tube", hanging->state());
    a.put_value("protocol/threads", static_cast<std::int32_t>(threads));
    return a;
  };
  int first_step = 0;
  StepCursor cursor;  // a mid-step checkpoint's place (step -1: none)
  std::vector<StepResult> results_so_far;  // completed steps with their window means
  if (control.resume) {
    const sim::StateArchive& a = *control.resume;
    sys.load_state(a, "dem/");
    acq.load(a, "acquisition/");
    first_step = a.get_value<std::int32_t>("protocol/next_step");
    total = a.get_value<std::int32_t>("protocol/total");
    std::vector<double> sums;
    a.get("protocol/sums", sums);
    if (sums.size() != 4 || first_step < 0 || first_step > steps)
      throw std::runtime_error("checkpoint: protocol state does not fit this experiment");
    loaded_mass = sums[0];
    next_snapshot = sums[1];
    out.max_timestep_used = sums[2];
    out.min_timestep_used = sums[3];
    out.dem_steps = a.get_value<std::int64_t>("protocol/dem_steps");
    a.get_value("protocol/rng", rng);
    if (hanging && a.has("protocol/hanging_tube")) {
      std::vector<double> h;
      a.get("protocol/hanging_tube", h);
      hanging->set_state(sys, h);
    }
    a.get("protocol/steps", out.steps);
    std::vector<double> times, files;
    a.get("protocol/snapshot_times", times);
    if (a.has("protocol/snapshot_files")) a.get("protocol/snapshot_files", files);
    if (vtk) vtk->resume(times, files);
    if (a.has("protocol/cursor")) a.get_value("protocol/cursor", cursor);
    if (a.has("protocol/results")) a.get("protocol/results", results_so_far);
  }

  try {
  for (int k = first_step; k < steps; ++k) {
    const auto& p = sys.particles();
    double z_release = e.protocol.release_height - r;
    if (e.protocol.pour_height_above_surface)
      z_release = rig::bed_surface_height(p, 0.5 * e.tube.tube_diameter) + *e.protocol.pour_height_above_surface + r;
    // Held at the tube's top (experiment_warnings says from which step).
    z_release = std::min(z_release, top - r);
    StepResult sr;
    sr.realization = realization;
    sr.step = k + 1;
    sr.release_height_m = z_release;
    const double t_end = (k + 1) * step_time;
    // Arrivals: Poisson (a hopper's discharge fluctuates) or evenly spaced.
    auto interval = [&] { return e.hopper.poisson_arrivals ? -std::log(1.0 - rng.uniform()) / rate : 1.0 / rate; };
    double next_arrival = k * step_time + interval();
    int poured = 0;
    double poured_mass = 0.0, last_added = 0.0;
    // Deep-bed rest: the bed deeper than deep_bed_depth below the surface
    // ignores wake requests until the step's last grain has fallen.
    const double deep = e.shortcuts.dem.sleeping ? e.shortcuts.dem.deep_bed_depth : 0.0;
    double fall_time = std::sqrt(2.0 * std::max(0.0, z_release - highest_grain_top(p)) / 9.81);
    if (deep > 0.0 && cursor.step != k) sys.set_wake_floor(highest_grain_top(p) - deep);
    const auto wall_t0 = std::chrono::steady_clock::now();
    const long long steps_t0 = out.dem_steps;
    // Quiet detection: sampled every millisecond once the step's grains have
    // all landed; a sample that breaks the test restarts the confirmation.
    const ShortcutSpec& sc = e.shortcuts;
    const bool detect = sc.quiet_fast_forward || sc.check_fast_forward;
    double next_sample = 0.0, quiet_since = -1.0;
    double f_lo[2] = {0, 0}, f_hi[2] = {0, 0};
    bool frozen_taken = false;
    double frozen[2] = {0, 0};
    int wall_idx[2] = {-1, -1};
    for (std::size_t w = 0; w < sys.walls().size(); ++w) {
      if (sys.walls()[w].name == "tube") wall_idx[0] = static_cast<int>(w);
      if (sys.walls()[w].name == "base") wall_idx[1] = static_cast<int>(w);
    }
    double seconds_before = 0.0;
    long long steps_at_start = steps_t0;
    if (cursor.step == k) {
      // Resuming inside this step: its loop state as it was (and the random
      // stream after its draws, not after the fresh start's above).
      sr = cursor.result;
      next_arrival = cursor.next_arrival;
      poured = cursor.poured;
      last_added = cursor.last_added;
      fall_time = cursor.fall_time;
      poured_mass = cursor.poured_mass;
      next_sample = cursor.next_sample;
      quiet_since = cursor.quiet_since;
      for (int a = 0; a < 2; ++a) { f_lo[a] = cursor.f_lo[a]; f_hi[a] = cursor.f_hi[a]; frozen[a] = cursor.frozen[a]; }
      frozen_taken = cursor.frozen_taken;
      seconds_before = cursor.seconds_before;
      steps_at_start = cursor.steps_t0;
      rng = cursor.rng;
      cursor.step = -1;
    }
    // A checkpoint inside the step (every control.checkpoint_seconds of run
    // time, and when asked to stop): the full state plus this loop's place.
    auto save_inside = [&] {
      if (!control.on_checkpoint) return;
      StepCursor c;
      c.step = k;
      c.result = sr;
      c.next_arrival = next_arrival;
      c.poured = poured;
      c.last_added = last_added;
      c.fall_time = fall_time;
      c.poured_mass = poured_mass;
      c.next_sample = next_sample;
      c.quiet_since = quiet_since;
      for (int a = 0; a < 2; ++a) { c.f_lo[a] = f_lo[a]; c.f_hi[a] = f_hi[a]; c.frozen[a] = frozen[a]; }
      c.frozen_taken = frozen_taken;
      c.seconds_before = seconds_before + std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_t0).count();
      c.steps_t0 = steps_at_start;
      c.rng = rng;
      sim::StateArchive state = save_state(k);
      state.put_value("protocol/cursor", c);
      state.put("protocol/results", results_so_far);
      control.on_checkpoint(state);
    };
    auto last_checkpoint = std::chrono::steady_clock::now();
    while (sys.time() < t_end - 0.5 * dt) {
      while (poured < grains_per_step && sys.time() >= next_arrival) {
        // This grain's size (a truncated normal distribution, or monodisperse).
        double ri = r;
        if (e.particle_diameter_sd > 0) {
          double z;
          do z = rng.normal(); while (std::fabs(z) > 2.0);  // as largest_particle_diameter()
          ri = 0.5 * (d + e.particle_diameter_sd * z);
        }
        // Random position in the release disk, not overlapping any grain.
        bool placed = false;
        for (int attempt = 0; attempt < 50 && !placed; ++attempt) {
          const sim::Vec3 at = hopper.draw_position(rng);
          const sim::Vec3 pos{at.x, at.y, z_release - d * rng.uniform()};
          bool free = true;
          const auto& q = sys.particles();
          for (std::size_t j = 0; j < q.size() && free; ++j) {
            const double dz = pos.z - q.z[j], reach = ri + q.radius[j];
            if (std::fabs(dz) >= reach) continue;
            const double dx = pos.x - q.x[j], dy = pos.y - q.y[j];
            free = dx * dx + dy * dy + dz * dz >= reach * reach * 1.0001;
          }
          if (!free || std::hypot(pos.x, pos.y) > 0.5 * e.tube.tube_diameter - ri) continue;
          const sim::Vec3 vel = hopper.draw_velocity(rng);
          const std::size_t idx = sys.add_particle(pos, vel, {}, ri, material);
          poured_mass += sys.particles().mass[idx];
          last_added = sys.time();
          placed = true;
        }
        if (!placed) break;  // no room this DEM step: try again on the next
        next_arrival += interval();
        ++poured;
      }
      if (deep > 0.0 && sys.wake_floor() > -1e300 &&
          ((poured >= grains_per_step && sys.diagnostics().ballistic == 0 && sys.time() >= last_added + fall_time) ||
           sys.time() >= t_end - e.protocol.averaging_window)) {
        // The pour is over (or the averaging window begins): the whole bed
        // wakes and takes the new load; wake requests dropped under the floor
        // (a contact let go, a light new contact) are not raised again.
        sys.set_wake_floor(-1e300);
        sys.wake_all();
      }
      sys.step();
      acq.after_step(sys);
      if (hanging) hanging->after_step(sys);
      ++out.dem_steps;
      out.max_timestep_used = std::max(out.max_timestep_used, sys.last_timestep());
      out.min_timestep_used = std::min(out.min_timestep_used, sys.last_timestep());
      if (detect && poured >= grains_per_step && !frozen_taken && sys.time() >= next_sample && sys.wake_floor() <= -1e300) {
        next_sample = sys.time() + 1e-3;
        const auto& q = sys.particles();
        double v2 = 0.0;
        for (std::size_t i = 0; i < q.size(); ++i) v2 = std::max(v2, q.vx[i] * q.vx[i] + q.vy[i] * q.vy[i] + q.vz[i] * q.vz[i]);
        const double weight = (loaded_mass + poured_mass) * 9.81;
        double f[2];
        for (int a = 0; a < 2; ++a) f[a] = wall_idx[a] >= 0 ? sys.walls()[wall_idx[a]].tally.force.z : 0.0;
        bool ok = v2 < sc.quiet_speed * sc.quiet_speed && sys.diagnostics().ballistic == 0;
        if (ok && quiet_since >= 0.0) {
          for (int a = 0; a < 2; ++a) {
            f_lo[a] = std::min(f_lo[a], f[a]);
            f_hi[a] = std::max(f_hi[a], f[a]);
            ok = ok && f_hi[a] - f_lo[a] <= sc.quiet_force_change * weight;
          }
        }
        if (!ok || quiet_since < 0.0) {
          quiet_since = ok ? sys.time() : -1.0;
          for (int a = 0; a < 2; ++a) f_lo[a] = f_hi[a] = f[a];
        } else if (sys.time() - quiet_since >= sc.quiet_confirmation) {
          sr.quiet_at_s = sys.time() - k * step_time;
          frozen_taken = true;
          for (int a = 0; a < 2; ++a) frozen[a] = f[a];
          if (sc.quiet_fast_forward && !sc.check_fast_forward) {
            // The bed is at rest: the rig and sensors record the rest of the
            // window from the frozen forces; the DEM clock jumps to the end.
            const double rest = t_end - sys.time();
            acq.hold(sys, rest);
            if (hanging) hanging->hold(sys, rest);
            // Snapshots due while the bed rests show it as it is now.
            for (bool first = true; vtk && next_snapshot <= t_end; next_snapshot += e.snapshot_interval, first = false) {
              if (first) vtk->write_frame(sys, clock(std::max(next_snapshot, sys.time())));
              else vtk->repeat_frame(clock(next_snapshot));
            }
            sys.skip_time(rest);
            sr.skipped_s = rest;
          }
        }
      }
      if (vtk && sys.time() >= next_snapshot) {
        vtk->write_frame(sys, clock(sys.time()));
        next_snapshot += e.snapshot_interval;
      }
      if (control.on_frame && control.frame_interval > 0 && sys.time() >= next_frame) {
        control.on_frame(sys);
        next_frame = (std::floor(sys.time() / control.frame_interval) + 1.0) * control.frame_interval;
      }
      if (progress && (out.dem_steps % 20000) == 0)
        progress({realization, k + 1, steps, sys.time(), steps * step_time, static_cast<double>(total + poured),
                  static_cast<double>(sys.diagnostics().asleep), static_cast<double>(sys.diagnostics().ballistic),
                  sys.last_timestep(), static_cast<double>(sys.diagnostics().sleeps),
                  static_cast<double>(sys.diagnostics().wakes), sys.team_threads(), sys.workers()});
      if ((out.dem_steps & 1023) == 0) {
        sys.check_finite();
        if (stop_requested()) {
          save_inside();  // resume continues from here
          break;
        }
        if (control.checkpoint_seconds > 0 &&
            std::chrono::duration<double>(std::chrono::steady_clock::now() - last_checkpoint).count() >= control.checkpoint_seconds) {
          save_inside();
          last_checkpoint = std::chrono::steady_clock::now();
        }
      }
    }
    if (stop_requested()) {
      out.interrupted = true;
      break;  // this step is incomplete: not reported
    }
    acq.end_step(k);
    total += poured;
    loaded_mass += poured_mass;
    sr.dem_steps = out.dem_steps - steps_at_start;
    sr.wall_seconds = seconds_before + std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_t0).count();
    if (frozen_taken && sc.check_fast_forward) {
      // Frozen values against the integrated DEM window means (filled in below).
      sr.check_wall_norm = frozen[0];
      sr.check_base_norm = frozen[1];
    }
    sr.grains = poured;
    sr.loaded_mass_kg = loaded_mass;
    sr.fill_height_m = rig::bed_surface_height(sys.particles(), 0.5 * e.tube.tube_diameter);
    sr.h_over_d = sr.fill_height_m / d;
    out.steps.push_back(sr);
    if (control.on_step) {
      sim::StateArchive state = save_state(k + 1);
      RealizationResult so_far = out;
      summarise(so_far, acq, e.shortcuts.check_fast_forward);
      state.put("protocol/results", so_far.steps);  // with the window means
      results_so_far = so_far.steps;
      control.on_step(state, so_far);
    }
  }
  } catch (const sim::SimulationError& err) {
    if (control.on_failure) {
      sim::StateArchive state;
      sys.save_state(state, "dem/");
      control.on_failure(state, sys, err.what());
    }
    throw;
  }
  if (!out.interrupted) acq.end_record(sys.last_timestep());
  summarise(out, acq, e.shortcuts.check_fast_forward);
  return out;
}

}  // namespace protocols
