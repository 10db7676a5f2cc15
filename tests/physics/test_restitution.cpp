// Verification 2: normal impacts with the reference pairs' restitution
// (0.9 glass-glass, 0.85 glass-PMMA, 0.8 glass-steel) rebound with the set
// coefficient within 1%, for impact speeds 0.1 to 3 m/s, with both laws.
#include <gtest/gtest.h>

#include "../support.hpp"

using namespace rigtest;

namespace {

double measured_restitution(sim::ContactLaw law, int wall_material, double v, bool sphere_pair) {
  Reference ref = reference_materials();
  sim::SimulationSettings set;
  set.gravity = {0, 0, 0};
  set.law = law;
  std::vector<int> wm;
  if (!sphere_pair) wm.push_back(wall_material);
  set.timestep = sim::timestep_bound(ref.table, {{ref.glass, 0.002}}, wm, 2.0 * v).recommended;
  sim::DemSystem sys(ref.table, set);
  const double R = 0.002;
  if (sphere_pair) {
    sys.add_particle({-R - 1e-7, 0, 0}, {v, 0, 0}, {}, R, ref.glass);
    sys.add_particle({R + 1e-7, 0, 0}, {-v, 0, 0}, {}, R, ref.glass);
    const auto r = record_impact(
        sys, [&](const sim::DemSystem& s) { return 2 * R - (s.particles().x[1] - s.particles().x[0]); },
        [](const sim::DemSystem&) { return 0.0; });
    return (r.v_out_1.x - r.v_out.x) / (2 * v);
  }
  sys.add_wall(plane("base", {0, 0, 0}, {0, 0, 1}, wall_material));
  sys.add_particle({0, 0, R + 1e-7}, {0, 0, -v}, {}, R, ref.glass);
  const auto r = record_impact(
      sys, [&](const sim::DemSystem& s) { return R - s.particles().z[0]; }, [](const sim::DemSystem&) { return 0.0; });
  return r.v_out.z / v;
}

class Restitution : public ::testing::TestWithParam<std::tuple<sim::ContactLaw, double>> {};

TEST_P(Restitution, ReferencePairsReboundWithTheSetCoefficient) {
  const auto [law, v] = GetParam();
  Reference ref = reference_materials();
  const double es = measured_restitution(law, ref.steel, v, false), ep = measured_restitution(law, ref.pmma, v, false),
               eg = measured_restitution(law, 0, v, true);
  std::printf("restitution %s at %.1f m/s: glass-steel %.5f (0.8), glass-pmma %.5f (0.85), glass-glass %.5f (0.9)\n",
              law == sim::ContactLaw::Liggghts ? "liggghts" : "corrected", v, es, ep, eg);
  EXPECT_NEAR(es, 0.8, 0.008) << "glass-steel at " << v << " m/s";
  EXPECT_NEAR(ep, 0.85, 0.0085) << "glass-pmma at " << v << " m/s";
  EXPECT_NEAR(eg, 0.9, 0.009) << "glass-glass at " << v << " m/s";
}

INSTANTIATE_TEST_SUITE_P(Speeds, Restitution,
                         ::testing::Combine(::testing::Values(sim::ContactLaw::Liggghts, sim::ContactLaw::Corrected),
                                            ::testing::Values(0.1, 0.3, 1.0, 3.0)));

// The damping calibration itself: the unclipped law gives e exactly (this is
// why LIGGGHTS' restitution is exact), the clipped law with beta_clipped too,
// while plain clipping with LIGGGHTS' beta would overshoot e.
TEST(RestitutionCalibration, DimensionlessImpactGivesTheSetCoefficient) {
  for (double e : {0.05, 0.3, 0.5, 0.8, 0.85, 0.9, 0.99}) {
    EXPECT_NEAR(sim::hertz_restitution(sim::damping_beta(e), false), e, 1e-6) << e;
    EXPECT_NEAR(sim::hertz_restitution(sim::damping_beta_clipped(e), true), e, 1e-6) << e;
  }
  EXPECT_GT(sim::hertz_restitution(sim::damping_beta(0.8), true), 0.805);
}

}  // namespace
