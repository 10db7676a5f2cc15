// Explicit scenes: particles, walls, materials, a duration and output
// intervals, read from YAML. Verification cases and demos run through this.
#pragma once
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "common/fields.hpp"
#include "common/units.hpp"
#include "sim/dem_system.hpp"
#include "sim/timestep.hpp"

namespace sim {

struct ParticleSpec {
  Vec3 position, velocity, angular_velocity;
  double radius = 0.0;
  int material = 0;
};

// A `fill:` entry's lattice (its material and the region's centre are read apart).
struct FillSpec {
  long long count = 0;
  double radius = 0.0, region_radius = 0.0, z_min = 0.0, z_max = 0.0;  // m
  double speed = 0.0;   // m/s, the largest
  long long seed = 1;
};

struct Scene {
  std::string source;  // file name (or "<embedded ...>")
  double duration = 0.0;
  std::optional<double> timestep;  // user-given; otherwise the recommended bound
  Vec3 gravity{0.0, 0.0, -common::kGravity};
  ContactLaw law = ContactLaw::Liggghts;
  std::optional<double> skin;  // m; unset: automatic
  int sort_every = 0;  // list builds between renumberings of the grains in cell order (0 = never)
  std::optional<double> max_impact_speed;
  // Initial overlaps accepted, as a fraction of the smaller radius (a settled
  // state written by a run has small static overlaps); 0 for hand-made scenes.
  double allowed_initial_overlap = 0.0;
  MaterialTable materials;
  std::vector<Wall> walls;
  std::vector<ParticleSpec> particles;
  double trajectory_interval = 0.0;  // 0 = none
  double wall_force_interval = 0.0;  // 0 = none
  bool write_final_state = false;    // out_dir/final_state.yaml: a scene to restart from
  // Sections the caller named for other layers to read (the rig's
  // `sensors:`), as given, by name; absent when the file has none.
  std::map<std::string, YAML::Node> other_sections;

  // The time step the run will use, and the bound it was checked against.
  TimestepBound bound() const;
  double effective_timestep() const;
};

// The scene file's own sections as key tables (common/fields.hpp): `scene:`,
// `output:`, a `particles:` entry and a `fill:` entry (their `material` is a
// name, read apart).
const common::Section<Scene>& scene_fields();
const common::Section<Scene>& scene_output_fields();
const common::Section<ParticleSpec>& particle_spec_fields();
const common::Section<FillSpec>& fill_fields();

// Parse and validate; throws InputError (file:line:col: key: message).
// `other_sections`: top-level keys the scene may have that sim does not read.
Scene load_scene_file(const std::string& path, const std::vector<std::string>& other_sections = {});
Scene load_scene_text(const std::string& text, const std::string& name, const std::vector<std::string>& other_sections = {});

// Creates the system for the scene (validated time step, walls, particles).
DemSystem build_system(const Scene& scene, int threads, bool choose_workers = false);

struct RunOptions {
  int threads = 1;
  bool choose_workers = false;  // see SimulationSettings::choose_workers
  bool progress = true;  // progress lines on stderr
  // Called after every step (e.g. the rig's load paths reading the wall tallies).
  std::function<void(const DemSystem&)> after_step;
};

struct RunSummary {
  std::int64_t steps = 0;
  double timestep = 0.0;
  double wall_seconds = 0.0;
  std::vector<std::pair<std::string, Vec3>> final_wall_forces;
  double total_weight = 0.0;  // sum of m |g|, N
};

// Writes `scene` with the particle state of `sys` as a scene file (full
// precision), so that a run can be continued or reused as an initial state.
void write_scene_state(const Scene& scene, const DemSystem& sys, double duration, const std::string& path);

// Runs the scene and writes out_dir/trajectory.csv and out_dir/wall_forces.csv.
RunSummary run_scene(const Scene& scene, const std::string& out_dir, const RunOptions& options);

}  // namespace sim
