#include "sim/scene_sections.hpp"

namespace sim {

using common::Range;
using common::YamlReader;
using common::did_you_mean;
using common::non_negative;
using common::positive;

const common::Section<Material>& material_fields() {
  static const auto table = [] {
    common::Section<Material> t("materials.NAME", "One material, under its name.");
    t.number("youngs_modulus", &Material::youngs_modulus, positive("Pa"), "Young's modulus").required();
    t.number("poisson_ratio", &Material::poisson_ratio, Range{-1.0, 0.5, true, false, ""}, "Poisson's ratio").required();
    t.number("density", &Material::density, positive("kg/m^3"), "of the solid").required();
    return t;
  }();
  return table;
}

const common::Section<PairInteraction>& interaction_fields() {
  static const auto table = [] {
    common::Section<PairInteraction> t("interactions[]", "Every pair of materials that can touch, named by `between: [a, b]`.");
    t.number("friction", &PairInteraction::friction, non_negative(""), "Coulomb's sliding coefficient").required();
    // Below 1e-3 the clipped law's damping calibration has no solution.
    t.number("restitution", &PairInteraction::restitution, Range{1e-3, 1.0, false, false, ""}, "normal coefficient of restitution")
        .required();
    return t;
  }();
  return table;
}

namespace {
std::vector<std::string> interaction_keys() {
  std::vector<std::string> k = interaction_fields().keys();
  k.insert(k.begin(), "between");
  return k;
}
}  // namespace

namespace {
PairInteraction stated(const PairCoefficients& c) {
  PairInteraction p;
  p.friction = c.friction;
  p.restitution = c.restitution;
  p.rolling_friction = c.rolling_friction;
  return p;
}
}  // namespace

std::string materials_yaml(const MaterialTable& mt, int skip) {
  std::string o = "materials:\n";
  for (int m = 0; m < mt.size(); ++m)
    if (m != skip) o += "  " + common::scalar_text(mt.material(m).name) + ": " + material_fields().flow(mt.material(m)) + "\n";
  o += "interactions:\n";
  for (int a = 0; a < mt.size(); ++a)
    for (int b = a; b < mt.size(); ++b)
      if (mt.has_pair(a, b) && a != skip && b != skip)
        o += "  - {between: [" + common::scalar_text(mt.material(a).name) + ", " + common::scalar_text(mt.material(b).name) + "], " +
             interaction_fields().pairs(stated(mt.pair(a, b))) + "}\n";
  return o;
}

MaterialTable read_materials(const YamlReader& r, const YAML::Node& materials, const YAML::Node& interactions) {
  MaterialTable table;
  r.expect_map(materials, "materials");
  for (auto it = materials.begin(); it != materials.end(); ++it) {
    if (!it->first.IsScalar()) r.fail(it->first, "materials", "a material name must be a plain name");
    const std::string name = it->first.Scalar();
    const std::string path = "materials." + name;
    if (table.find(name) >= 0) r.fail(it->first, path, "material defined twice");
    const YAML::Node m = it->second;
    r.expect_map(m, path);
    Material mat;
    mat.name = name;
    material_fields().read(r, m, mat, path);
    table.add_material(mat);
  }
  r.expect_sequence(interactions, "interactions");
  for (std::size_t k = 0; k < interactions.size(); ++k) {
    const std::string path = "interactions[" + std::to_string(k) + "]";
    const YAML::Node in = interactions[k];
    r.expect_map(in, path);
    r.check_keys(in, path, interaction_keys());
    const YAML::Node between = r.require(in, "between", path);
    if (!between.IsSequence() || between.size() != 2) r.fail(between, path + ".between", "expected two material names");
    int ids[2];
    for (int s = 0; s < 2; ++s) {
      const std::string name = r.string(between[s], path + ".between");
      ids[s] = table.find(name);
      if (ids[s] < 0) {
        std::vector<std::string> names;
        for (int q = 0; q < table.size(); ++q) names.push_back(table.material(q).name);
        std::string msg = "unknown material '" + name + "'";
        const std::string g = did_you_mean(name, names);
        if (!g.empty()) msg += "; did you mean '" + g + "'?";
        r.fail(between[s], path + ".between", msg + " (defined: " + common::join_names(names) + ")");
      }
    }
    if (table.has_pair(ids[0], ids[1])) r.fail(in, path, "this pair of materials is defined twice");
    PairInteraction pi;
    interaction_fields().read(r, in, pi, path, {"between"});
    table.set_interaction(ids[0], ids[1], pi);
  }
  return table;
}

const common::Section<Wall>& plane_wall_fields() {
  static const auto table = [] {
    common::Section<Wall> t("walls[] (type: plane)", "A plane, besides its `type` and `material` (a name from `materials`).");
    t.text("name", &Wall::name, "names it in wall_forces.csv and for a load path's `wall`").required();
    t.vector3("point", &Wall::point, "m", "a point on it").required();
    t.vector3("normal", &Wall::direction, "", "towards the grains (any length)").required();
    return t;
  }();
  return table;
}

const common::Section<Wall>& cylinder_wall_fields() {
  static const auto table = [] {
    common::Section<Wall> t("walls[] (type: cylinder)",
                            "The inside of a cylinder, besides its `type`, `material` and `axial_extent` ([min, max] along the "
                            "axis from `point`, m; infinite when not given).");
    t.text("name", &Wall::name, "names it in wall_forces.csv and for a load path's `wall`").required();
    t.vector3("point", &Wall::point, "m", "a point on its axis").required();
    t.vector3("axis", &Wall::direction, "", "its axis (any length)").required();
    t.number("radius", &Wall::radius, positive("m"), "of its inside").required();
    return t;
  }();
  return table;
}

std::vector<Wall> read_walls(const YamlReader& r, const YAML::Node& walls, const MaterialTable& table) {
  std::vector<Wall> out;
  r.expect_sequence(walls, "walls");
  for (std::size_t k = 0; k < walls.size(); ++k) {
    const std::string path = "walls[" + std::to_string(k) + "]";
    const YAML::Node w = walls[k];
    r.expect_map(w, path);
    Wall wall;
    const std::string type = r.string(r.require(w, "type", path), path + ".type");
    if (type == "plane") {
      wall.shape = WallShape::Plane;
      plane_wall_fields().read(r, w, wall, path, {"type", "material"});
    } else if (type == "cylinder") {
      wall.shape = WallShape::Cylinder;
      cylinder_wall_fields().read(r, w, wall, path, {"type", "material", "axial_extent"});
      const YAML::Node ext = w["axial_extent"];
      if (ext.IsDefined()) {
        if (!ext.IsSequence() || ext.size() != 2) r.fail(ext, path + ".axial_extent", "expected [min, max] in m along the axis from `point`");
        wall.axial_min = r.number(ext[0], path + ".axial_extent[0]", Range{});
        wall.axial_max = r.number(ext[1], path + ".axial_extent[1]", Range{});
        if (!(wall.axial_max > wall.axial_min)) r.fail(ext, path + ".axial_extent", "max must exceed min");
      }
    } else {
      r.fail(w["type"], path + ".type", "unknown wall type '" + type + "' (allowed: plane, cylinder)");
    }
    for (const Wall& o : out)
      if (o.name == wall.name) r.fail(w["name"], path + ".name", "wall name '" + wall.name + "' is used twice");
    const double len = norm(wall.direction);
    if (!(len > 0.0)) r.fail(w, path, "direction vector must be non-zero");
    wall.direction *= 1.0 / len;
    const std::string mat = r.string(r.require(w, "material", path), path + ".material");
    wall.material = table.find(mat);
    if (wall.material < 0) r.fail(w["material"], path + ".material", "unknown material '" + mat + "'");
    out.push_back(wall);
  }
  return out;
}

}  // namespace sim
