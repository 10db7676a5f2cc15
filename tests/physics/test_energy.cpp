// Verification 5: with e = 1 and mu = 0, a box of colliding spheres conserves
// total energy (kinetic + Hertz elastic 8/15 E* sqrt(R*) delta^(5/2)) over 10^6
// steps to a stated bound, and halving dt cuts the error about fourfold
// (velocity Verlet is second order).
#include <gtest/gtest.h>

#include "../support.hpp"

using namespace rigtest;

namespace {

double elastic_energy(const sim::DemSystem& sys) {
  const auto& p = sys.particles();
  const auto& mt = sys.materials();
  double u = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      const double d = p.radius[i] + p.radius[j] - norm(p.position(i) - p.position(j));
      if (d > 0) {
        const double reff = p.radius[i] * p.radius[j] / (p.radius[i] + p.radius[j]);
        u += 8.0 / 15.0 * mt.pair(p.material[i], p.material[j]).effective_youngs * std::sqrt(reff) * std::pow(d, 2.5);
      }
    }
    for (const auto& w : sys.walls()) {
      Vec3 n;
      const double gap = w.surface_gap(p.position(i), p.radius[i], n);
      if (gap < 0)
        u += 8.0 / 15.0 * mt.pair(p.material[i], w.material).effective_youngs * std::sqrt(p.radius[i]) *
             std::pow(-gap, 2.5);
    }
  }
  return u;
}

// Largest |E(t) - E(0)| / E(0) over the run, sampled every 100 steps.
double energy_error(double dt, long steps) {
  Reference ref = reference_materials(/*elastic=*/true, /*friction_scale=*/0.0);
  sim::SimulationSettings set;
  set.timestep = dt;
  set.gravity = {0, 0, 0};
  sim::DemSystem sys(ref.table, set);
  const double L = 0.012, R = 0.002;
  const Vec3 normals[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  for (int k = 0; k < 6; ++k) sys.add_wall(plane("w" + std::to_string(k), normals[k] * (-L), normals[k], ref.steel));
  std::uint64_t s = 12345;
  auto uni = [&] { s = s * 6364136223846793005ULL + 1442695040888963407ULL; return (s >> 11) * (1.0 / 9007199254740992.0) - 0.5; };
  for (int ix = 0; ix < 3; ++ix)
    for (int iy = 0; iy < 3; ++iy)
      for (int iz = 0; iz < 3; ++iz)
        sys.add_particle({(ix - 1) * 0.007, (iy - 1) * 0.007, (iz - 1) * 0.007}, {uni(), uni(), uni()}, {}, R, ref.glass);
  const double e0 = sys.kinetic_energy() + elastic_energy(sys);
  double worst = 0.0;
  for (long k = 0; k < steps; ++k) {
    sys.step();
    if (k % 100 == 0) worst = std::max(worst, std::fabs(sys.kinetic_energy() + elastic_energy(sys) - e0) / e0);
  }
  return worst;
}

TEST(EnergyConservation, ElasticFrictionlessBoxOverAMillionSteps) {
  // dt = 2.5e-7 s is half the default for this scene (contacts last ~2e-5 s).
  const long steps = 1000000;
  const double err = energy_error(2.5e-7, steps);
  const double err_half = energy_error(1.25e-7, 2 * steps);
  RecordProperty("energy_error", std::to_string(err));
  RecordProperty("energy_error_half_dt", std::to_string(err_half));
  std::printf("max relative energy error: dt %.3g -> %.3e, dt/2 -> %.3e, ratio %.2f\n", 2.5e-7, err, err_half,
              err / err_half);
  EXPECT_LT(err, 1e-3);
  EXPECT_GT(err / err_half, 3.0);  // second order: 4 expected
  EXPECT_LT(err / err_half, 5.5);
}

}  // namespace
