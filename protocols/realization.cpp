#include "protocols/realization.hpp"

#include <cmath>
#include <stdexcept>

#include "common/units.hpp"
#include "common/yaml_reader.hpp"
#include "protocols/experiment_checks.hpp"

namespace protocols {

namespace {

sim::SimulationSettings dem_settings(const Experiment& e, int threads, const RealizationControl& control) {
  sim::SimulationSettings set;
  set.timestep = experiment_timestep(e);
  set.gravity = {0, 0, -common::kGravity};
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
  if (!set.shortcuts.max_timestep) set.shortcuts.max_timestep = experiment_stable_timestep(e);
  return set;
}

// Adds the rig's walls to `sys` (the tube's in height bins of one diameter)
// and bounds the domain; returns the number of bins.
int install_rig(sim::DemSystem& sys, const Experiment& e) {
  const double d = e.particle_diameter;
  const int layers = static_cast<int>(std::ceil((e.tube.gap + e.tube.tube_length) / d));
  for (sim::Wall& w : rig::rig_walls(e.tube, e.materials)) {
    if (w.name == "tube") w.enable_height_bins(0.0, d, layers);
    sys.add_wall(w);
  }
  // The tube with a margin of one grain: beyond it a grain has passed through a wall.
  const double R = 0.5 * e.tube.tube_diameter + d, top_z = e.tube.gap + e.tube.tube_length + 0.5 + d;
  sys.set_domain({-R, -R, -d}, {R, R, top_z});
  return layers;
}

// The record's layout: the experiment's sensors, this realization's noise,
// the tube's bins, and the step windows, known in advance (pour, then wait;
// the value is the mean over the step's last averaging_window).
rig::AcquisitionSpec acquisition_spec(const Experiment& e, int index, int layers, double step_time) {
  rig::AcquisitionSpec s = e.sensors;
  s.realization = static_cast<std::uint64_t>(index);
  s.layers = {"tube", e.particle_diameter, layers};
  s.steps.clear();
  for (int k = 0; k < e.step_count(); ++k)
    s.steps.push_back({k * step_time, (k + 1) * step_time - e.protocol.averaging_window, (k + 1) * step_time});
  return s;
}

}  // namespace

Realization::Realization(const Experiment& exp, int index_, int threads_, const RealizationControl& control)
    : e(exp), index(index_), threads(threads_), step_time(exp.pour_duration() + exp.protocol.waiting_time),
      tube_top(exp.tube.gap + exp.tube.tube_length), sys(exp.materials, dem_settings(exp, threads_, control)),
      layers(install_rig(sys, exp)), acq(acquisition_spec(exp, index_, layers, step_time), sys),
      hopper(exp.hopper, exp.particle_diameter, exp.flux(), exp.protocol.radial_velocity),
      rng(common::Xoshiro256::stream(exp.seed, static_cast<std::uint64_t>(index_), 1u << 20)) {
  out.timestep = sys.settings().timestep;
  out.max_timestep_used = 0.0;
  out.min_timestep_used = 1e300;
  out.acquisition_spec = acq.spec();
  if (!control.record_dir.empty()) acq.record_to(control.record_dir, control.resume != nullptr);
  // The tube on its wall mount (tube.hanging): the wall the wall path reads, on that path's mount.
  if (e.tube.hanging) {
    for (const rig::PathSensors& ps : acq.spec().paths)
      for (std::size_t w = 0; w < sys.walls().size(); ++w)
        if (!hanging && ps.path.role() == rig::PathRole::Tube && sys.walls()[w].name == ps.path.wall)
          hanging.emplace(sys, w, ps.path.mount);
    if (!hanging) throw common::InputError(e.source + ": tube.hanging needs a sensors path on the tube (wall: tube; its mount)");
  }
  if (!control.snapshot_dir.empty() && e.snapshot_interval > 0) {
    vtk.emplace(control.snapshot_dir, "grains");
    vtk->write_walls(sys, 0.5 * e.tube.tube_diameter, 0.0, tube_top);
  }
}

common::StateArchive Realization::save(int next_step) const {
  common::StateArchive a;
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
}

common::StateArchive Realization::save(const StepCursor& cursor) const {
  common::StateArchive a = save(cursor.step);
  a.put_value(kStepCursorKey, cursor);
  a.put("protocol/results", results_so_far);
  return a;
}

int Realization::load(const common::StateArchive& a, StepCursor& cursor) {
  sys.load_state(a, "dem/");
  acq.load(a, "acquisition/");
  const int next_step = a.get_value<std::int32_t>("protocol/next_step");
  total = a.get_value<std::int32_t>("protocol/total");
  std::vector<double> sums;
  a.get("protocol/sums", sums);
  if (sums.size() != 4 || next_step < 0 || next_step > e.step_count())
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
  cursor = StepCursor{};
  if (a.has("protocol/cursor"))
    throw std::runtime_error("checkpoint: taken inside step " + std::to_string(next_step + 1) +
                             " by an earlier build of rig, whose record of a step's place this build does not read; "
                             "resume it with that build, or run the realization again");
  if (a.has(kStepCursorKey)) a.get_value(kStepCursorKey, cursor);
  if (a.has("protocol/results")) a.get("protocol/results", results_so_far);
  return next_step;
}

}  // namespace protocols
