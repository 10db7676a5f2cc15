#include "protocols/step_filling.hpp"

#include <cmath>
#include <csignal>
#include <optional>
#include <sstream>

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

// Height of the free surface: the top of the highest grain (0 for an empty tube).
double surface_height(const sim::ParticleArrays& p) {
  double h = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) h = std::max(h, p.z[i] + p.radius[i]);
  return h;
}

}  // namespace

double experiment_timestep(const Experiment& e) {
  const int pm = e.materials.find(e.particle_material);
  const std::vector<int> walls = {e.materials.find(e.tube.tube_material), e.materials.find(e.tube.base_material)};
  const double drop = e.protocol.pour_height_above_surface ? std::max(*e.protocol.pour_height_above_surface, e.protocol.release_height)
                                                           : e.protocol.release_height;
  const double v = std::sqrt(2 * 9.81 * drop) + e.hopper.exit_velocity + e.protocol.radial_velocity;
  const double smallest = 0.5 * (e.particle_diameter - 2.0 * e.particle_diameter_sd);
  const sim::TimestepBound b = sim::timestep_bound(e.materials, {{pm, smallest}}, walls, v);
  if (e.timestep && *e.timestep > b.stable) {
    std::ostringstream os;
    os << e.source << ": numerics.timestep: " << *e.timestep << " s exceeds the stable bound " << b.stable << " s (set by the "
       << b.limiting << ")";
    throw sim::InputError(os.str());
  }
  return e.timestep ? *e.timestep : b.recommended;
}

RealizationResult run_realization(const Experiment& e, int realization, int threads,
                                  const std::function<void(const ProgressInfo&)>& progress,
                                  const std::string& snapshot_dir) {
  RealizationResult out;
  const double dt = experiment_timestep(e);
  out.timestep = dt;
  sim::SimulationSettings set;
  set.timestep = dt;
  set.gravity = {0, 0, -9.81};
  set.law = e.law;
  set.threads = threads;
  sim::DemSystem sys(e.materials, set);
  const double d = e.particle_diameter, r = 0.5 * d;
  std::vector<sim::Wall> walls = rig::rig_walls(e.tube, e.materials);
  const int layers = static_cast<int>(std::ceil((e.tube.gap + e.tube.tube_length) / d));
  for (auto& w : walls)
    if (w.name == "tube") w.enable_height_bins(0.0, d, layers);
  for (const auto& w : walls) sys.add_wall(w);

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
  out.acquisition_spec = acq_spec;

  sensors::Xoshiro256 rng = sensors::Xoshiro256::stream(e.seed, static_cast<std::uint64_t>(realization), 1u << 20);
  const int material = e.materials.find(e.particle_material);
  const double m_p = e.particle_mass();
  const int grains_per_step = std::max(1, static_cast<int>(std::llround(e.step_mass() / m_p)));
  const double rate = e.flux() / m_p;  // grains per second
  const double release_r = (e.hopper.release_radius > 0 ? e.hopper.release_radius : 0.5 * e.hopper.outlet_diameter);
  const double top = e.tube.gap + e.tube.tube_length;
  int total = 0;
  double loaded_mass = 0.0;
  std::optional<sim::VtkSeries> vtk;
  double next_snapshot = 0.0;
  if (!snapshot_dir.empty() && e.snapshot_interval > 0) {
    vtk.emplace(snapshot_dir, "grains");
    vtk->write_walls(sys, 0.5 * e.tube.tube_diameter, 0.0, top);
  }

  for (int k = 0; k < steps; ++k) {
    const auto& p = sys.particles();
    double z_release = e.protocol.release_height - r;
    if (e.protocol.pour_height_above_surface) z_release = surface_height(p) + *e.protocol.pour_height_above_surface + r;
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
    double poured_mass = 0.0;
    while (sys.time() < t_end - 0.5 * dt) {
      while (poured < grains_per_step && sys.time() >= next_arrival) {
        // This grain's size (a truncated normal distribution, or monodisperse).
        double ri = r;
        if (e.particle_diameter_sd > 0) {
          double z;
          do z = rng.normal(); while (std::fabs(z) > 2.0);
          ri = 0.5 * (d + e.particle_diameter_sd * z);
        }
        // Random position in the release disk, not overlapping any grain.
        bool placed = false;
        for (int attempt = 0; attempt < 50 && !placed; ++attempt) {
          const double rho = release_r * std::sqrt(rng.uniform()), phi = 2 * M_PI * rng.uniform();
          const sim::Vec3 pos{rho * std::cos(phi), rho * std::sin(phi), z_release - d * rng.uniform()};
          bool free = true;
          const auto& q = sys.particles();
          for (std::size_t j = 0; j < q.size() && free; ++j) {
            const double dz = pos.z - q.z[j], reach = ri + q.radius[j];
            if (std::fabs(dz) >= reach) continue;
            const double dx = pos.x - q.x[j], dy = pos.y - q.y[j];
            free = dx * dx + dy * dy + dz * dz >= reach * reach * 1.0001;
          }
          if (!free || std::hypot(pos.x, pos.y) > 0.5 * e.tube.tube_diameter - ri) continue;
          const double a = 2 * M_PI * rng.uniform();
          const sim::Vec3 vel{e.protocol.radial_velocity * std::cos(a), e.protocol.radial_velocity * std::sin(a),
                              -e.hopper.exit_velocity};
          const std::size_t idx = sys.add_particle(pos, vel, {}, ri, material);
          poured_mass += sys.particles().mass[idx];
          placed = true;
        }
        if (!placed) break;  // no room this DEM step: try again on the next
        next_arrival += interval();
        ++poured;
      }
      sys.step();
      acq.after_step(sys);
      ++out.dem_steps;
      if (vtk && sys.time() >= next_snapshot) {
        vtk->write_frame(sys);
        next_snapshot += e.snapshot_interval;
      }
      if (progress && (out.dem_steps % 20000) == 0)
        progress({realization, k + 1, steps, sys.time(), steps * step_time, static_cast<double>(total + poured)});
      if ((out.dem_steps & 1023) == 0) {
        sys.check_finite();
        if (stop_requested()) break;
      }
    }
    if (stop_requested()) {
      out.interrupted = true;
      break;  // this step is incomplete: not reported
    }
    total += poured;
    loaded_mass += poured_mass;
    sr.grains = poured;
    sr.loaded_mass_kg = loaded_mass;
    sr.fill_height_m = surface_height(sys.particles());
    sr.h_over_d = sr.fill_height_m / d;
    out.steps.push_back(sr);
  }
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
  }
  return out;
}

}  // namespace protocols
