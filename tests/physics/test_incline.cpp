// Verification 4: a sphere on an inclined plane rolls without slip,
// a = 5/7 g sin(theta), below the slip threshold tan(theta) < 7/2 mu, and
// slides with a = g (sin(theta) - mu cos(theta)) above it. Tolerance 1%.
#include <gtest/gtest.h>

#include "../support.hpp"

using namespace rigtest;

namespace {

struct InclineResult { double acceleration, rolling_ratio; };

InclineResult roll_down(sim::ContactLaw law, double theta_deg, double mu) {
  Reference ref = reference_materials(false, mu / 0.45);  // scales glass-steel to mu
  const double th = theta_deg * M_PI / 180.0, g = 9.81, R = 0.002;
  const Vec3 n{std::sin(th), 0.0, std::cos(th)};
  const Vec3 downhill{std::cos(th), 0.0, -std::sin(th)};
  sim::SimulationSettings set;
  set.gravity = {0, 0, -g};
  set.law = law;
  set.timestep = sim::timestep_bound(ref.table, {{ref.glass, R}}, {ref.steel}, 0.5).recommended;
  sim::DemSystem sys(ref.table, set);
  sys.add_wall(plane("incline", {0, 0, 0}, n, ref.steel));
  // Start at the static overlap so the normal transient is small.
  const double m = 2500.0 * 4.0 / 3.0 * M_PI * R * R * R;
  const double E = ref.table.pair(ref.glass, ref.steel).effective_youngs;
  const double delta = std::pow(m * g * std::cos(th) / (4.0 / 3.0 * E * std::sqrt(R)), 2.0 / 3.0);
  sys.add_particle(n * (R - delta), {}, {}, R, ref.glass);
  auto speed = [&] { return dot(sys.particles().velocity(0), downhill); };
  const double t1 = 0.01, t2 = 0.05;
  while (sys.time() < t1) sys.step();
  const double v1 = speed(), time1 = sys.time();
  while (sys.time() < t2) sys.step();
  const double v2 = speed(), time2 = sys.time();
  // For rolling, the spin about the axis n x downhill times R equals the speed.
  const Vec3 axis = cross(n, downhill);
  const double w = dot(sys.particles().angular_velocity(0), axis);
  return {(v2 - v1) / (time2 - time1), w * R / v2};
}

class Incline : public ::testing::TestWithParam<sim::ContactLaw> {};

TEST_P(Incline, RollsWithoutSlipBelowTheThreshold) {
  const double th = 20.0, mu = 0.45;  // tan 20 = 0.36 < 3.5 * 0.45
  const auto r = roll_down(GetParam(), th, mu);
  const double expected = 5.0 / 7.0 * 9.81 * std::sin(th * M_PI / 180.0);
  std::printf("incline 20 deg, mu 0.45: a = %.5f m/s^2 (5/7 g sin = %.5f), v/(R w) = %.5f\n", r.acceleration, expected,
              r.rolling_ratio);
  EXPECT_NEAR(r.acceleration, expected, 0.01 * expected);
  EXPECT_NEAR(r.rolling_ratio, 1.0, 0.01);
}

TEST_P(Incline, SlidesAboveTheThreshold) {
  const double th = 30.0, mu = 0.1;  // tan 30 = 0.58 > 3.5 * 0.1
  const auto r = roll_down(GetParam(), th, mu);
  const double t = th * M_PI / 180.0;
  const double expected = 9.81 * (std::sin(t) - mu * std::cos(t));
  std::printf("incline 30 deg, mu 0.1: a = %.5f m/s^2 (g (sin - mu cos) = %.5f)\n", r.acceleration, expected);
  EXPECT_NEAR(r.acceleration, expected, 0.01 * expected);
  EXPECT_LT(r.rolling_ratio, 0.9);  // the contact point slips
}

INSTANTIATE_TEST_SUITE_P(Laws, Incline, ::testing::Values(sim::ContactLaw::Liggghts, sim::ContactLaw::Corrected));

}  // namespace
