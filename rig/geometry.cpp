#include "rig/geometry.hpp"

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

Roughness parse_roughness(const std::string& name) {
  if (name == "smooth") return Roughness::Smooth;
  if (name == "P120") return Roughness::P120;
  if (name == "P40") return Roughness::P40;
  throw std::invalid_argument("unknown roughness '" + name + "' (allowed: smooth, P120, P40)");
}

std::vector<sim::Wall> rig_walls(const RigGeometry& g, const sim::MaterialTable& materials) {
  if (!(g.tube_diameter > 0 && g.tube_length > 0 && g.gap >= 0)) throw std::invalid_argument("rig geometry: bad dimensions");
  const int tube_mat = materials.find(g.tube_contact_material()), base_mat = materials.find(g.base_material);
  if (tube_mat < 0) throw std::invalid_argument("rig geometry: unknown tube material '" + g.tube_contact_material() + "'");
  if (base_mat < 0) throw std::invalid_argument("rig geometry: unknown base material '" + g.base_material + "'");
  sim::Wall base;
  base.name = "base";
  base.shape = sim::WallShape::Plane;
  base.point = {0, 0, 0};
  base.direction = {0, 0, 1};
  base.material = base_mat;
  sim::Wall tube;
  tube.name = "tube";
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
