// Verification 6: a small bed poured into a tube (hanging 0.5 mm above the
// base, as in the rig) and relaxed: the vertical forces the particles exert on
// the base and on the tube wall add up to the bed's weight within 0.1%.
#include <gtest/gtest.h>

#include "../support.hpp"

using namespace rigtest;

namespace {

TEST(StaticBalance, BasePlusWallCarryTheWeight) {
  Reference ref = reference_materials();
  // Lower restitution only to settle quickly; friction as in the reference.
  ref.table.set_interaction(ref.glass, ref.glass, {0.4, 0.3});
  ref.table.set_interaction(ref.glass, ref.steel, {0.45, 0.3});
  ref.table.set_interaction(ref.glass, ref.pmma, {0.3, 0.3});
  sim::SimulationSettings set;
  set.gravity = {0, 0, -9.81};
  const double R = kBedGrainRadius;
  set.timestep = sim::timestep_bound(ref.table, {{ref.glass, R}}, {ref.steel, ref.pmma}, 1.5).recommended;
  sim::DemSystem sys(ref.table, set);
  add_static_balance_bed(sys, ref);
  double weight = 0.0;
  for (double m : sys.particles().mass) weight += m * 9.81;
  while (sys.time() < 0.4) sys.step();
  // Average over 20 ms to remove the last vibrations.
  double base = 0.0, wall = 0.0;
  int n = 0;
  while (sys.time() < 0.42) {
    sys.step();
    base += sys.walls()[0].tally.force.z;
    wall += sys.walls()[1].tally.force.z;
    ++n;
  }
  base /= n;
  wall /= n;
  std::printf("weight %.6g N, base %.6g N, wall %.6g N, KE %.3g J\n", weight, -base, -wall, sys.kinetic_energy());
  EXPECT_NEAR(-(base + wall), weight, 1e-3 * weight);
  EXPECT_GT(sys.walls()[1].tally.contacts, 10);  // the bed really presses on the tube wall
}

// The load a grain carries (DemSystem::contact_load) in a stack of three
// equal grains resting on the base: the top one carries its own weight from
// below (1 W), the middle one the top's from above and two from below (3 W),
// the bottom one two from above and three from the base (5 W). Within 0.5 %
// once the stack has settled.
TEST(StaticBalance, AStackOfThreeCarriesOneThreeAndFiveWeights) {
  Reference ref = reference_materials();
  ref.table.set_interaction(ref.glass, ref.glass, {0.4, 0.3});
  ref.table.set_interaction(ref.glass, ref.steel, {0.45, 0.3});
  sim::SimulationSettings set;
  set.gravity = {0, 0, -9.81};
  const double R = 0.002;
  set.timestep = sim::timestep_bound(ref.table, {{ref.glass, R}}, {ref.steel}, 1.5).recommended;
  sim::DemSystem sys(ref.table, set);
  sys.add_wall(plane("base", {0, 0, 0}, {0, 0, 1}, ref.steel));
  for (int k = 0; k < 3; ++k) sys.add_particle({0, 0, R + k * 2 * R}, {}, {}, R, ref.glass);
  while (sys.time() < 0.1) sys.step();
  const double w = sys.particles().mass[0] * 9.81;
  const std::vector<double> load = sys.contact_load();
  ASSERT_EQ(load.size(), 3u);
  // The grains in the order added, bottom first.
  EXPECT_NEAR(load[0] / w, 5.0, 0.025);
  EXPECT_NEAR(load[1] / w, 3.0, 0.015);
  EXPECT_NEAR(load[2] / w, 1.0, 0.005);
}

}  // namespace
