// Analytic walls: planes and the inside of a cylinder. Each wall has its own
// material and a tally of the force and torque the particles exert on it,
// optionally resolved by height (force summed over particles in z-bins).
#pragma once
#include <string>
#include <vector>

#include "common/vec3.hpp"

namespace sim {

using common::Vec3;

enum class WallShape { Plane, Cylinder };

struct WallTally {
  Vec3 force;   // force exerted by the particles on the wall, N
  Vec3 torque;  // about the wall's reference point, N m
  int contacts = 0;
  // Height-resolved force (by particle centre z); empty when not requested.
  double bin_z0 = 0.0, bin_dz = 0.0;
  std::vector<Vec3> bin_force;
  // Per bin: the force pressing into the wall along its normal (for the tube:
  // the radial force, as in the paper's layer-resolved profiles).
  std::vector<double> bin_normal_force;
};

struct Wall {
  std::string name;
  WallShape shape = WallShape::Plane;
  Vec3 point;        // plane: a point on it; cylinder: a point on the axis
  Vec3 direction;    // plane: unit normal towards the particles; cylinder: unit axis
  double radius = 0; // cylinder only
  // Cylinder only: extent along the axis, relative to `point` (lets the tube end
  // above the base, as in the rig's 0.5 mm gap). Infinite by default.
  double axial_min = -1e300, axial_max = 1e300;
  int material = 0;
  // Rigid translation velocity (m/s): contacts slide against a moving wall
  // (a tube hanging on its mount). Its position is `point`, moved by whoever
  // moves the wall.
  Vec3 velocity;
  WallTally tally;

  // Signed gap between the sphere surface and the wall; contact when < 0.
  // Writes the unit normal from the wall towards the particle centre.
  inline double surface_gap(const Vec3& c, double r, Vec3& n_out) const;
  // The same for a known shape (a loop over one wall's grains need not branch on it).
  inline double plane_gap(const Vec3& c, double r, Vec3& n_out) const;
  inline double cylinder_gap(const Vec3& c, double r, Vec3& n_out) const;

  // Gap used to pick contact candidates at list builds: for a cylinder of
  // finite extent the axial window is widened by r + skin, so a grain about to
  // enter the tube's range is already a candidate.
  inline double candidate_gap(const Vec3& c, double r, double skin) const;

  void enable_height_bins(double z0, double dz, int count) {
    tally.bin_z0 = z0; tally.bin_dz = dz; tally.bin_force.assign(count, Vec3{});
    tally.bin_normal_force.assign(count, 0.0);
  }
};

[[gnu::always_inline]] inline double Wall::plane_gap(const Vec3& c, double r, Vec3& n_out) const {
  n_out = direction;
  return dot(c - point, direction) - r;
}

[[gnu::always_inline]] inline double Wall::cylinder_gap(const Vec3& c, double r, Vec3& n_out) const {
  const Vec3 d = c - point;
  const double a = dot(d, direction);
  if (a < axial_min || a > axial_max) { n_out = Vec3{}; return 1e300; }
  const Vec3 radial = d - a * direction;
  const double rho = norm(radial);
  // Inward normal: from the wall towards the axis. On the axis any is valid.
  n_out = rho > 0.0 ? radial * (-1.0 / rho) : Vec3{1, 0, 0};
  return radius - rho - r;
}

[[gnu::always_inline]] inline double Wall::surface_gap(const Vec3& c, double r, Vec3& n_out) const {
  return shape == WallShape::Plane ? plane_gap(c, r, n_out) : cylinder_gap(c, r, n_out);
}

inline double Wall::candidate_gap(const Vec3& c, double r, double skin) const {
  Vec3 n;
  if (shape == WallShape::Plane) return surface_gap(c, r, n);
  const Vec3 d = c - point;
  const double a = dot(d, direction);
  if (a < axial_min - r - skin || a > axial_max + r + skin) return 1e300;
  return radius - norm(d - a * direction) - r;
}

}  // namespace sim
