// The rig's geometry and its two load paths: a PMMA tube hanging `gap` above
// a base plate (so the wall and the base carry load independently), and the
// hopper above. Builds the DEM walls for it.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "common/fields.hpp"
#include "sim/material.hpp"
#include "sim/walls.hpp"

namespace rig {

// Particle-wall friction of the tube's surface. The paper did not measure it
// for the sandpaper walls; these defaults are assumptions (see docs/rig-model.md):
// smooth PMMA 0.3 (the paper's simulation value); P120 (~125 um grit) 0.6 and
// P40 (~425 um) 0.8, chosen so the rough walls roughly double the wall force,
// as measured. Any value can be given instead.
enum class Roughness { Smooth, P120, P40 };
double roughness_friction(Roughness r);
const std::vector<std::pair<std::string, Roughness>>& roughness_names();  // smooth, P120, P40
Roughness parse_roughness(const std::string& name);  // one of roughness_names(); throws on others

struct RigGeometry {
  double tube_diameter = 0.052;   // m, inner
  double tube_length = 0.30;      // m: the paper's simulated column (the lab's tube: 0.60)
  double gap = 0.0005;            // m between the tube's lower end and the base
  std::string tube_material = "pmma";
  std::string base_material = "steel";
  Roughness roughness = Roughness::Smooth;
  std::optional<double> wall_friction;  // overrides the roughness preset
  // The material the tube's wall contacts use: a roughened tube's surface is
  // a material of its own (tube_material's elastic properties, its own
  // friction), so the roughness never reaches the base. Empty: tube_material.
  std::string surface_material;
  // The tube hangs on its wall mount and moves with it (rig::HangingTube);
  // false: a rigid tube, the mount only records.
  bool hanging = false;
  double hopper_height = 0.30;    // m above the base: the release height of the reference case
  double wall_friction_value() const { return wall_friction ? *wall_friction : roughness_friction(roughness); }
  const std::string& tube_contact_material() const { return surface_material.empty() ? tube_material : surface_material; }
};

// The experiment's `tube:` and `base:` sections (the materials are checked
// against the file's `materials:` by the experiment's reader).
const common::Section<RigGeometry>& tube_fields();
const common::Section<RigGeometry>& base_fields();

// The base plane (z = 0, name "base") and the tube (name "tube"): a cylinder
// about the z axis from z = gap to z = gap + length.
std::vector<sim::Wall> rig_walls(const RigGeometry& g, const sim::MaterialTable& materials);

}  // namespace rig
