#include "rig/geometry.hpp"

#include "rig/load_path.hpp"

#include <stdexcept>

namespace rig {

double roughness_friction(Roughness r) {
  switch (r) {
    case Roughness::Smooth: return 0.3;
    case Roughness::P120: return 0.6;
    case Roughness::P40: return 0.8;
  }
  return 0.3;
}

const std::vector<std::pair<std::string, Roughness>>& roughness_names() {
  static const std::vector<std::pair<std::string, Roughness>> names{
      {"smooth", Roughness::Smooth}, {"P120", Roughness::P120}, {"P40", Roughness::P40}};
  return names;
}

Roughness parse_roughness(const std::string& name) {
  for (const auto& [word, r] : roughness_names())
    if (word == name) return r;
  throw std::invalid_argument("unknown roughness '" + name + "' (allowed: smooth, P120, P40)");
}

const common::Section<RigGeometry>& tube_fields() {
  static const auto table = [] {
    common::Section<RigGeometry> t("tube", "The PMMA tube, hanging a gap above the base plate.");
    t.number("diameter", &RigGeometry::tube_diameter, common::positive("m"), "inner diameter").required();
    t.number("length", &RigGeometry::tube_length, common::positive("m"), "length of the column (the lab's tube: 0.6)");
    t.number("gap", &RigGeometry::gap, common::non_negative("m"), "between the tube's lower end and the base plate");
    t.choice("roughness", &RigGeometry::roughness, roughness_names(),
             "the wall's surface: sets the particle-wall friction to 0.3, 0.6 or 0.8 (the rough values are assumptions)");
    t.optional_number("wall_friction", &RigGeometry::wall_friction, common::non_negative(""), "the roughness's value",
                      "particle-wall friction of the tube's surface, instead of the roughness's");
    t.text("material", &RigGeometry::tube_material, "the tube's material (one of the materials section's)");
    t.flag("hanging", &RigGeometry::hanging, "the tube hangs on its wall mount and moves with it; false: rigid");
    return t;
  }();
  return table;
}

const common::Section<RigGeometry>& base_fields() {
  static const auto table = [] {
    common::Section<RigGeometry> t("base", "The base plate the bed rests on.");
    t.text("material", &RigGeometry::base_material, "the base plate's material");
    return t;
  }();
  return table;
}

std::vector<sim::Wall> rig_walls(const RigGeometry& g, const sim::MaterialTable& materials) {
  if (!(g.tube_diameter > 0 && g.tube_length > 0 && g.gap >= 0)) throw std::invalid_argument("rig geometry: bad dimensions");
  const int tube_mat = materials.find(g.tube_contact_material()), base_mat = materials.find(g.base_material);
  if (tube_mat < 0) throw std::invalid_argument("rig geometry: unknown tube material '" + g.tube_contact_material() + "'");
  if (base_mat < 0) throw std::invalid_argument("rig geometry: unknown base material '" + g.base_material + "'");
  sim::Wall base;
  base.name = kBaseWall;
  base.shape = sim::WallShape::Plane;
  base.point = {0, 0, 0};
  base.direction = {0, 0, 1};
  base.material = base_mat;
  sim::Wall tube;
  tube.name = kTubeWall;
  tube.shape = sim::WallShape::Cylinder;
  tube.point = {0, 0, 0};
  tube.direction = {0, 0, 1};
  tube.radius = 0.5 * g.tube_diameter;
  tube.axial_min = g.gap;
  tube.axial_max = g.gap + g.tube_length;
  tube.material = tube_mat;
  return {base, tube};
}

}  // namespace rig
