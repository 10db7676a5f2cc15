// Particle state as structure of arrays: one contiguous array per field, so the
// integrator and contact loops stream through memory. `id` is stable and
// independent of the array index (which a later reordering may change).
#pragma once
#include <cstdint>
#include <vector>

#include "common/vec3.hpp"

namespace sim {

using common::Vec3;

struct ParticleArrays {
  std::vector<double> x, y, z;
  std::vector<double> vx, vy, vz;
  std::vector<double> wx, wy, wz;   // angular velocity
  std::vector<double> fx, fy, fz;   // force of the current step
  std::vector<double> tx, ty, tz;   // torque of the current step
  std::vector<double> radius, mass, inv_mass, inv_inertia;
  std::vector<int> material;
  std::vector<std::int64_t> id;

  std::size_t size() const { return x.size(); }

  Vec3 position(std::size_t i) const { return {x[i], y[i], z[i]}; }
  Vec3 velocity(std::size_t i) const { return {vx[i], vy[i], vz[i]}; }
  Vec3 angular_velocity(std::size_t i) const { return {wx[i], wy[i], wz[i]}; }
  Vec3 force(std::size_t i) const { return {fx[i], fy[i], fz[i]}; }

  // Appends a solid sphere of the given density.
  std::size_t add(std::int64_t stable_id, const Vec3& pos, const Vec3& vel, const Vec3& omega,
                  double r, double density, int material_index);
};

}  // namespace sim
