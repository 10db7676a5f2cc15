// Verification 1: elastic head-on impacts against analytic Hertz theory
// (contact duration 2.87 (m*^2/(R* E*^2 v))^(1/5), peak overlap and force),
// within 1% at the default (automatic) time step, for both contact laws.
#include <gtest/gtest.h>

#include "../support.hpp"

using namespace rigtest;

namespace {

// Default time step for a scene whose largest speed is v (as Scene::bound()).
double default_dt(const Reference& ref, double v, bool with_wall) {
  std::vector<int> wm;
  if (with_wall) wm.push_back(ref.steel);
  return sim::timestep_bound(ref.table, {{ref.glass, 0.002}}, wm, 2.0 * v).recommended;
}

class HertzImpact : public ::testing::TestWithParam<std::tuple<sim::ContactLaw, double>> {};

TEST_P(HertzImpact, SpherePlaneMatchesHertzTheory) {
  const auto [law, v] = GetParam();
  Reference ref = reference_materials(/*elastic=*/true);
  sim::SimulationSettings set;
  set.timestep = default_dt(ref, v, true);
  set.gravity = {0, 0, 0};
  set.law = law;
  sim::DemSystem sys(ref.table, set);
  sys.add_wall(plane("base", {0, 0, 0}, {0, 0, 1}, ref.steel));
  const double R = 0.002;
  sys.add_particle({0, 0, R + 1e-6}, {0, 0, -v}, {}, R, ref.glass);
  const auto res = record_impact(
      sys, [&](const sim::DemSystem& s) { return R - s.particles().z[0]; },
      [](const sim::DemSystem& s) { return std::fabs(s.walls()[0].tally.force.z); });
  const double m = sys.particles().mass[0];
  const double E = ref.table.pair(ref.glass, ref.steel).effective_youngs;
  std::printf("sphere-plane %s %.1f m/s, dt %.3g s: errors duration %.3f%%, overlap %.3f%%, force %.3f%%\n",
              law == sim::ContactLaw::Liggghts ? "liggghts" : "corrected", v, set.timestep,
              100 * relative_error(res.duration, sim::hertz_contact_time(E, R, m, v)),
              100 * relative_error(res.max_overlap, sim::hertz_max_overlap(E, R, m, v)),
              100 * relative_error(res.max_force, sim::hertz_max_force(E, R, m, v)));
  EXPECT_LT(relative_error(res.duration, sim::hertz_contact_time(E, R, m, v)), 0.01) << "dt " << set.timestep;
  EXPECT_LT(relative_error(res.max_overlap, sim::hertz_max_overlap(E, R, m, v)), 0.01);
  EXPECT_LT(relative_error(res.max_force, sim::hertz_max_force(E, R, m, v)), 0.01);
  EXPECT_NEAR(res.v_out.z, v, 1e-3 * v);  // elastic: full rebound
}

TEST_P(HertzImpact, SphereSphereMatchesHertzTheory) {
  const auto [law, v] = GetParam();
  Reference ref = reference_materials(true);
  sim::SimulationSettings set;
  set.timestep = default_dt(ref, v, false);
  set.gravity = {0, 0, 0};
  set.law = law;
  sim::DemSystem sys(ref.table, set);
  const double R = 0.002;
  sys.add_particle({-R - 1e-6, 0, 0}, {v, 0, 0}, {}, R, ref.glass);
  sys.add_particle({R + 1e-6, 0, 0}, {-v, 0, 0}, {}, R, ref.glass);
  const auto res = record_impact(
      sys, [&](const sim::DemSystem& s) { return 2 * R - (s.particles().x[1] - s.particles().x[0]); },
      [](const sim::DemSystem& s) { return std::fabs(s.particles().fx[0]); });
  const double m = sys.particles().mass[0];
  const double E = ref.table.pair(ref.glass, ref.glass).effective_youngs;
  const double vrel = 2 * v, Reff = R / 2, meff = m / 2;
  std::printf("sphere-sphere %s %.1f m/s, dt %.3g s: errors duration %.3f%%, overlap %.3f%%, force %.3f%%\n",
              law == sim::ContactLaw::Liggghts ? "liggghts" : "corrected", v, set.timestep,
              100 * relative_error(res.duration, sim::hertz_contact_time(E, Reff, meff, vrel)),
              100 * relative_error(res.max_overlap, sim::hertz_max_overlap(E, Reff, meff, vrel)),
              100 * relative_error(res.max_force, sim::hertz_max_force(E, Reff, meff, vrel)));
  EXPECT_LT(relative_error(res.duration, sim::hertz_contact_time(E, Reff, meff, vrel)), 0.01);
  EXPECT_LT(relative_error(res.max_overlap, sim::hertz_max_overlap(E, Reff, meff, vrel)), 0.01);
  EXPECT_LT(relative_error(res.max_force, sim::hertz_max_force(E, Reff, meff, vrel)), 0.01);
  EXPECT_NEAR(res.v_out.x, -v, 1e-3 * v);
}

INSTANTIATE_TEST_SUITE_P(Laws, HertzImpact,
                         ::testing::Combine(::testing::Values(sim::ContactLaw::Liggghts, sim::ContactLaw::Corrected),
                                            ::testing::Values(0.1, 1.0, 3.0)));

}  // namespace
