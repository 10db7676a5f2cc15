// A stepwise filling experiment as the lab runs it, read from YAML: tube,
// particles, materials, hopper, protocol, sensors, numerics. Every field has an
// SI unit and a default; the defaults are the paper's reference case
// (d = 4 mm, D = 52 mm, smooth wall, release from the top of the 30 cm column).
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/fields.hpp"
#include "rig/acquisition.hpp"
#include "rig/geometry.hpp"
#include "sim/contact_law.hpp"
#include "sim/dem_system.hpp"
#include "protocols/hopper.hpp"
#include "sim/material.hpp"

namespace protocols {

struct ProtocolSpec {
  int steps = 10;
  std::optional<double> step_mass;      // kg; default 0.050 (D / 52 mm)^2
  std::optional<double> loaded_mass;    // kg; if given, steps = ceil(M_L / m_s)
  double waiting_time = 60.0;           // s after each pour
  double averaging_window = 20.0;       // s at the end of each step
  std::optional<double> flux;           // kg/s; default: the hopper's Beverloo flux
  double release_height = 0.30;         // m above the base (the reference: top of the 30 cm column)
  std::optional<double> pour_height_above_surface;  // m: release H above the current free surface instead
  double radial_velocity = 0.0;         // m/s: random radial release speed (the paper's 0.1 m/s case)
};

// The shortcuts of a run (all but sleeping on by default; --brute-force turns them off).
struct ShortcutSpec {
  // Quiet-window fast-forward: once every grain of the step has landed and,
  // for `quiet_confirmation`, no grain is faster than `quiet_speed` and neither
  // the wall nor the base force moves by more than `quiet_force_change` of the
  // loaded weight, the DEM stops and the rig and sensors record the rest of the
  // window with the forces frozen (the mounts still ring down, the gauges
  // still add noise).
  bool quiet_fast_forward = true;
  double quiet_speed = 0.005;          // m/s
  double quiet_force_change = 0.001;   // of M g
  double quiet_confirmation = 0.1;     // s
  // Check mode: detect quiet but integrate the whole window anyway, and report
  // the frozen values against the integrated window means.
  bool check_fast_forward = false;
  // Deep-bed rest (needs dem.sleeping): while a step pours, a sleeping grain
  // more than deep_bed_depth below the bed's top ignores wake requests, so the
  // bed below the impact zone rests (sim::DemSystem::set_wake_floor); when the
  // pour is over the whole bed wakes. An approximation: the deep bed takes the
  // pour's load only after the pour.
  double deep_bed_depth = 0.0;  // m; 0 = off
  // Core shortcuts (sleeping grains, ballistic flight, adaptive dt) with their
  // thresholds; max_timestep 0 = the stable bound. Sleeping is off: a sleeping
  // grain's wall contact keeps the friction it had when it fell asleep while
  // the load above it grows, and that biased the step-1 wall force by +0.008
  // of M g (3.7 standard errors, 4 seeds each; docs/performance.md), for no
  // gain in run time once the quiet window is fast-forwarded.
  sim::Shortcuts dem = [] {
    sim::Shortcuts s;
    s.sleeping = false;
    s.ballistic = true;
    s.adaptive_timestep = true;
    return s;
  }();
  void all_off() { quiet_fast_forward = false; check_fast_forward = false; dem.sleeping = dem.ballistic = dem.adaptive_timestep = false; deep_bed_depth = 0.0; }
};

struct Experiment {
  std::string source;
  std::string name = "reference";
  rig::RigGeometry tube;
  double particle_diameter = 0.004;     // m (mean)
  double particle_diameter_sd = 0.0;    // m: normal size distribution truncated at +-2 sd; 0 = monodisperse
  std::string particle_material = "glass";
  sim::MaterialTable materials;
  HopperSpec hopper;
  ProtocolSpec protocol;
  int realizations = 1;
  std::uint64_t seed = 1;
  std::optional<double> timestep;       // s; default: the automatic bound
  double max_overlap = 0.1;             // overlap guard, fraction of the smaller radius
  double energy_tolerance = 0.05;       // energy guard: allowed rise, fraction of kinetic + elastic energy
  sim::ContactLaw law = sim::ContactLaw::Liggghts;
  rig::AcquisitionSpec sensors;
  double snapshot_interval = 0.0;       // s between ParaView snapshots; 0 = none
  ShortcutSpec shortcuts;

  double step_mass() const;             // kg
  double flux() const;                  // kg/s
  int step_count() const;
  double particle_mass() const;         // kg
  int grains_per_step() const;          // the grains one step pours, step_mass / particle_mass rounded
  // A step that ended having poured fewer than this share of its grains (the
  // release region had no room for the rest in time) is reported as short.
  static constexpr double kShortPourShare = 0.98;
  std::string short_pour_note(int poured) const;  // "" when the step poured its grains
  // The largest diameter a pour can draw (the distribution is cut at +2 sd).
  double largest_particle_diameter() const { return particle_diameter + 2.0 * particle_diameter_sd; }
  double pour_duration() const { return step_mass() / flux(); }
};

// The experiment file's own sections (tube, base, hopper and sensors have
// theirs next to their structs): one line per key, in experiment_fields.cpp.
const common::Section<Experiment>& experiment_fields();
const common::Section<Experiment>& particle_fields();
const common::Section<ProtocolSpec>& protocol_fields();
const common::Section<Experiment>& run_fields();  // top level: realizations, seed
const common::Section<Experiment>& numerics_fields();
const common::Section<Experiment>& output_fields();
const common::Section<ShortcutSpec>& shortcut_fields();
// Every key of an experiment file, section by section, at its default: a
// Markdown reference (docs/reference.md's keys) or a YAML file with each
// key's unit and range as a comment (`rig reference`).
std::string experiment_keys_markdown();
std::string experiment_keys_yaml();

// The paper's reference experiment, examples/simulation/reference.yaml
// compiled in (the embedded default of `rig run`), and the name it is read under.
const char* reference_experiment_yaml();
const char* reference_experiment_name();
// Reads and validates; `overrides` are "key.path=value" strings (--set).
Experiment load_experiment_text(const std::string& text, const std::string& name,
                                const std::vector<std::string>& overrides = {});
Experiment load_experiment_file(const std::string& path, const std::vector<std::string>& overrides = {});
// True if the YAML text is a map with this top-level key (false for text that is not YAML).
bool has_top_level_key(const std::string& text, const char* key);
// True if the YAML text is an experiment (has a `protocol` section), not a scene.
bool is_experiment(const std::string& text);
// The fully resolved experiment as YAML (stored with every result).
std::string resolved_yaml(const Experiment& e);

}  // namespace protocols
