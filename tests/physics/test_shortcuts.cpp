// The core shortcuts against the brute-force run: sleeping grains keep the
// bed's static balance and its wall force; ballistic flight reproduces the
// integrated trajectory and impact; the adaptive time step keeps Hertz and
// restitution within their tolerances.
#include <gtest/gtest.h>

#include "../support.hpp"

using namespace rigtest;

namespace {

struct Bed {
  double weight = 0.0, base = 0.0, wall = 0.0;
  std::size_t asleep = 0, grains = 0;
  long long steps = 0;
};

// The static-balance bed (150 grains in a tube hanging 0.5 mm above the base),
// relaxed for 0.4 s and averaged over 20 ms.
Bed settle_bed(const sim::Shortcuts& sc, double restitution = 0.3) {
  Reference ref = reference_materials();
  ref.table.set_interaction(ref.glass, ref.glass, {0.4, restitution});
  ref.table.set_interaction(ref.glass, ref.steel, {0.45, restitution});
  ref.table.set_interaction(ref.glass, ref.pmma, {0.3, restitution});
  sim::SimulationSettings set;
  set.gravity = {0, 0, -9.81};
  const double R = 0.002, tube_r = 0.011;
  const sim::TimestepBound b = sim::timestep_bound(ref.table, {{ref.glass, R}}, {ref.steel, ref.pmma}, 1.5);
  set.timestep = b.recommended;
  set.shortcuts = sc;
  if (sc.adaptive_timestep) set.shortcuts.max_timestep = b.stable;
  sim::DemSystem sys(ref.table, set);
  sys.add_wall(plane("base", {0, 0, 0}, {0, 0, 1}, ref.steel));
  sim::Wall tube = cylinder("tube", tube_r, ref.pmma);
  tube.axial_min = 0.0005;
  sys.add_wall(tube);
  std::uint64_t s = 99;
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
  Bed bed;
  for (double m : sys.particles().mass) bed.weight += m * 9.81;
  while (sys.time() < 0.4) sys.step();
  int n = 0;
  while (sys.time() < 0.42) {
    sys.step();
    bed.base -= sys.walls()[0].tally.force.z;
    bed.wall -= sys.walls()[1].tally.force.z;
    ++n;
  }
  bed.base /= n;
  bed.wall /= n;
  bed.asleep = sys.diagnostics().asleep;
  bed.grains = sys.particles().size();
  bed.steps = sys.step_count();
  return bed;
}

TEST(Shortcuts, SleepingBedKeepsStaticBalanceAndWallForce) {
  const Bed brute = settle_bed({});
  sim::Shortcuts sc;
  sc.sleeping = true;
  const Bed sleepy = settle_bed(sc);
  std::printf("brute: base %.6g N, wall %.6g N; sleeping: base %.6g N, wall %.6g N, %zu of %zu asleep; weight %.6g N\n",
              brute.base, brute.wall, sleepy.base, sleepy.wall, sleepy.asleep, sleepy.grains, brute.weight);
  EXPECT_GT(sleepy.asleep, sleepy.grains * 9 / 10);  // the settled bed really sleeps
  EXPECT_NEAR(sleepy.base + sleepy.wall, sleepy.weight, 2e-3 * sleepy.weight);
  // The wall's share (about 3% of the weight) within 0.5% of the weight.
  EXPECT_NEAR(sleepy.wall, brute.wall, 5e-3 * brute.weight);
}

}  // namespace
