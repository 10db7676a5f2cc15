// Shared helpers for the verification tests: the paper's material table and a
// recorder for single impacts (contact duration, peak overlap and force, rebound).
#pragma once
#include <cmath>
#include <cstring>
#include <cstdint>
#include <ostream>
#include <string>

#include "sim/dem_system.hpp"
#include "sim/timestep.hpp"

namespace sim {
// Readable parameter names in test listings.
inline void PrintTo(ContactLaw law, std::ostream* os) { *os << (law == ContactLaw::Liggghts ? "liggghts" : "corrected"); }
}  // namespace sim

namespace rigtest {

using common::Vec3;

struct Reference {
  sim::MaterialTable table;
  int glass, steel, pmma;
};

// rig.md: glass 10 GPa/0.2/2500, steel base 200 GPa/0.3, PMMA wall 3 GPa/0.4;
// pairs glass-glass 0.4/0.9, glass-steel 0.45/0.8, glass-pmma 0.3/0.85.
// `elastic` sets every restitution to 1.
inline Reference reference_materials(bool elastic = false, double friction_scale = 1.0) {
  Reference r;
  r.glass = r.table.add_material({"glass", 10.0e9, 0.2, 2500.0});
  r.steel = r.table.add_material({"steel", 200.0e9, 0.3, 7800.0});
  r.pmma = r.table.add_material({"pmma", 3.0e9, 0.4, 1180.0});
  auto e = [&](double v) { return elastic ? 1.0 : v; };
  r.table.set_interaction(r.glass, r.glass, {0.4 * friction_scale, e(0.9)});
  r.table.set_interaction(r.glass, r.steel, {0.45 * friction_scale, e(0.8)});
  r.table.set_interaction(r.glass, r.pmma, {0.3 * friction_scale, e(0.85)});
  r.table.set_interaction(r.steel, r.steel, {0.45, e(0.8)});
  r.table.set_interaction(r.pmma, r.pmma, {0.3, e(0.85)});
  r.table.set_interaction(r.steel, r.pmma, {0.3, e(0.85)});
  return r;
}

inline sim::Wall plane(const std::string& name, Vec3 point, Vec3 normal, int material) {
  sim::Wall w;
  w.name = name;
  w.shape = sim::WallShape::Plane;
  w.point = point;
  w.direction = normal * (1.0 / common::norm(normal));
  w.material = material;
  return w;
}

inline sim::Wall cylinder(const std::string& name, double radius, int material) {
  sim::Wall w;
  w.name = name;
  w.shape = sim::WallShape::Cylinder;
  w.direction = {0, 0, 1};
  w.radius = radius;
  w.material = material;
  return w;
}

struct ImpactResult {
  double duration = 0.0;     // s, contact start and end interpolated between steps
  double max_overlap = 0.0;  // m
  double max_force = 0.0;    // N, normal force magnitude
  Vec3 v_out, w_out;         // rebound velocity and spin of particle 0
  Vec3 v_out_1, w_out_1;     // of particle 1 (sphere-sphere)
};

// Steps `sys` (one sphere + a wall, or two spheres) until the contact has
// begun and ended; overlap_fn gives the signed overlap (> 0 in contact),
// force_fn the contact force magnitude.
template <class OverlapFn, class ForceFn>
ImpactResult record_impact(sim::DemSystem& sys, OverlapFn overlap_fn, ForceFn force_fn, long max_steps = 50000000) {
  ImpactResult r;
  const double dt = sys.settings().timestep;
  double prev = overlap_fn(sys);
  double t_start = -1.0;
  for (long s = 0; s < max_steps; ++s) {
    sys.step();
    const double d = overlap_fn(sys);
    if (d > 0.0) {
      if (t_start < 0.0) t_start = sys.time() - dt * d / (d - prev);
      r.max_overlap = std::max(r.max_overlap, d);
      r.max_force = std::max(r.max_force, force_fn(sys));
    } else if (t_start >= 0.0) {
      r.duration = sys.time() - dt * (-d) / (prev - d) - t_start;
      break;
    }
    prev = d;
  }
  // The LIGGGHTS law is slightly attractive at the very end; step a little
  // further so that the rebound state is final.
  for (int s = 0; s < 10; ++s) sys.step();
  const auto& p = sys.particles();
  r.v_out = p.velocity(0);
  r.w_out = p.angular_velocity(0);
  if (p.size() > 1) { r.v_out_1 = p.velocity(1); r.w_out_1 = p.angular_velocity(1); }
  return r;
}

// The static-balance bed: the base plane, a tube of radius 11 mm hanging
// 0.5 mm above it, and 150 glass grains (R = 2 mm) on a jittered lattice with
// small random sideways velocities (fixed generator, so every caller gets the
// same start).
inline constexpr double kBedGrainRadius = 0.002, kBedTubeRadius = 0.011;
// seed: the small random offsets and velocities of the grains (another seed is
// another realization of the same bed).
inline void add_static_balance_bed(sim::DemSystem& sys, const Reference& ref, std::uint64_t seed = 99) {
  const double R = kBedGrainRadius, tube_r = kBedTubeRadius;
  sys.add_wall(plane("base", {0, 0, 0}, {0, 0, 1}, ref.steel));
  sim::Wall tube = cylinder("tube", tube_r, ref.pmma);
  tube.axial_min = 0.0005;
  sys.add_wall(tube);
  std::uint64_t s = seed;
  auto uni = [&] { s = s * 6364136223846793005ULL + 1442695040888963407ULL; return (s >> 11) * (1.0 / 9007199254740992.0) - 0.5; };
  int count = 0;
  for (int layer = 0; count < 150; ++layer)
    for (int ix = -2; ix <= 2 && count < 150; ++ix)
      for (int iy = -2; iy <= 2 && count < 150; ++iy) {
        const double x = ix * 0.0042 + 1e-4 * uni(), y = iy * 0.0042 + 1e-4 * uni();
        if (std::hypot(x, y) > tube_r - R - 1e-4) continue;
        sys.add_particle({x, y, R + 0.0005 + layer * 0.0042}, {0.1 * uni(), 0.1 * uni(), 0}, {}, R, ref.glass);
        ++count;
      }
}

// A dense, agitated bed in the tube (8 layers of 4 mm glass beads, random
// velocities up to 0.5 m/s), run `steps` steps with `workers(step)` threads
// running the team of `set`; returns positions, velocities, spins, f_x and
// f_z of every grain and each wall's z force and z torque, for bitwise
// comparisons of variants.
inline std::vector<double> agitated_tube_bed(sim::SimulationSettings set, int steps, int (*workers)(int) = nullptr) {
  Reference ref = reference_materials();
  set.timestep = 5e-7;
  sim::DemSystem sys(ref.table, set);
  sys.add_wall(plane("base", {0, 0, 0}, {0, 0, 1}, ref.steel));
  sys.add_wall(cylinder("tube", 0.026, ref.pmma));
  std::uint64_t s = 5;
  auto uni = [&] { s = s * 6364136223846793005ULL + 1442695040888963407ULL; return (s >> 11) * (1.0 / 9007199254740992.0) - 0.5; };
  for (int iz = 0; iz < 8; ++iz)
    for (int ix = -5; ix <= 5; ++ix)
      for (int iy = -5; iy <= 5; ++iy)
        if (std::hypot(ix, iy) * 0.0041 < 0.0235)
          sys.add_particle({ix * 0.0041, iy * 0.0041, 0.0021 + iz * 0.0041}, {uni(), uni(), uni()}, {}, 0.002, ref.glass);
  for (int k = 0; k < steps; ++k) {
    if (workers) sys.set_workers(workers(k));
    sys.step();
  }
  const auto& p = sys.particles();
  std::vector<double> state;
  for (const auto* v : {&p.x, &p.y, &p.z, &p.vx, &p.vy, &p.vz, &p.wx, &p.wy, &p.wz, &p.fx, &p.fz}) state.insert(state.end(), v->begin(), v->end());
  for (const auto& w : sys.walls()) {
    state.push_back(w.tally.force.z);
    state.push_back(w.tally.torque.z);
  }
  return state;
}

inline bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

inline double relative_error(double got, double want) { return std::fabs(got - want) / std::fabs(want); }

}  // namespace rigtest
