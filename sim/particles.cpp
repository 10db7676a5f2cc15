#include "sim/particles.hpp"

#include <cmath>

namespace sim {

std::size_t ParticleArrays::add(std::int64_t stable_id, const Vec3& pos, const Vec3& vel,
                                const Vec3& omega, double r, double density, int material_index) {
  x.push_back(pos.x); y.push_back(pos.y); z.push_back(pos.z);
  vx.push_back(vel.x); vy.push_back(vel.y); vz.push_back(vel.z);
  wx.push_back(omega.x); wy.push_back(omega.y); wz.push_back(omega.z);
  fx.push_back(0.0); fy.push_back(0.0); fz.push_back(0.0);
  tx.push_back(0.0); ty.push_back(0.0); tz.push_back(0.0);
  const double m = density * 4.0 / 3.0 * M_PI * r * r * r;
  radius.push_back(r);
  mass.push_back(m);
  inv_mass.push_back(1.0 / m);
  inv_inertia.push_back(1.0 / (0.4 * m * r * r));  // solid sphere, I = 2/5 m r^2
  material.push_back(material_index);
  id.push_back(stable_id);
  return x.size() - 1;
}

}  // namespace sim
