// The sections of an input file that describe the DEM's world: `materials:`,
// `interactions:` and `walls:` (scenes and experiment files share them).
#pragma once
#include <vector>

#include "common/fields.hpp"
#include "common/yaml_reader.hpp"
#include "sim/material.hpp"
#include "sim/walls.hpp"

namespace sim {

using common::YamlReader;

// One material (`materials.NAME`) and one pair (`interactions[]`, besides its
// `between`); shared with experiment files.
const common::Section<Material>& material_fields();
const common::Section<PairInteraction>& interaction_fields();
// The `materials:` and `interactions:` sections, written back.
std::string materials_yaml(const MaterialTable& table, int skip_material = -1);

// The `materials:` and `interactions:` sections (shared with experiment files).
MaterialTable read_materials(const YamlReader& r, const YAML::Node& materials, const YAML::Node& interactions);
// A `walls:` entry of each type (its `type` and `material`, and a cylinder's
// `axial_extent`, are read apart).
const common::Section<Wall>& plane_wall_fields();
const common::Section<Wall>& cylinder_wall_fields();
// The `walls:` section; material names resolved against the table.
std::vector<Wall> read_walls(const YamlReader& r, const YAML::Node& walls, const MaterialTable& materials);

}  // namespace sim
