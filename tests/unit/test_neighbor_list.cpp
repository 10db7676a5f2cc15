// The Verlet list against brute force, its rebuild rule, and history carry-over.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "../support.hpp"
#include "sim/neighbor_list.hpp"

using namespace rigtest;

namespace {

sim::ParticleArrays random_cloud(int n, std::uint64_t seed) {
  sim::ParticleArrays p;
  std::uint64_t s = seed;
  auto uni = [&] { s = s * 6364136223846793005ULL + 1442695040888963407ULL; return (s >> 11) * (1.0 / 9007199254740992.0); };
  for (int i = 0; i < n; ++i)
    p.add(i, {0.05 * uni(), 0.05 * uni(), 0.2 * uni()}, {}, {}, 0.001 + 0.002 * uni(), 2500, 0);
  return p;
}

TEST(NeighborList, MatchesBruteForceForPolydisperseSpheres) {
  for (int threads : {1, 2}) {
    auto p = random_cloud(3000, 5);
    sim::NeighborList nl;
    const double skin = 0.0004;
    nl.build(p, skin, threads);
    std::set<std::pair<int, int>> got;
    for (std::size_t i = 0; i < p.size(); ++i)
      for (int k = nl.offset[i]; k < nl.offset[i + 1]; ++k) got.insert({static_cast<int>(i), nl.neighbor[k]});
    const auto want = brute_force_pairs(p, skin);
    EXPECT_EQ(got.size(), nl.pairs());  // no duplicates
    const std::set<std::pair<int, int>> want_set(want.begin(), want.end());
    EXPECT_EQ(got, want_set);
    EXPECT_GT(want.size(), 100u);
  }
}

TEST(NeighborList, RebuildsOnlyAfterHalfSkinDisplacement) {
  Reference ref = reference_materials();
  sim::SimulationSettings set;
  set.timestep = 1e-6;
  set.gravity = {0, 0, 0};
  set.skin = 0.0004;
  sim::DemSystem sys(ref.table, set);
  sys.add_particle({0, 0, 0}, {0.1, 0, 0}, {}, 0.002, ref.glass);  // 0.1 m/s: 2e-4 m in 2000 steps
  sys.add_particle({0.01, 0, 0}, {}, {}, 0.002, ref.glass);
  sys.step();
  const auto after_first = sys.diagnostics().neighbor_rebuilds;
  for (int k = 0; k < 1990; ++k) sys.step();  // 1.99e-4 m < skin/2
  EXPECT_EQ(sys.diagnostics().neighbor_rebuilds, after_first);
  for (int k = 0; k < 20; ++k) sys.step();    // passes skin/2
  EXPECT_EQ(sys.diagnostics().neighbor_rebuilds, after_first + 1);
}

// A sliding contact must give the same result whether or not the list is
// rebuilt during it (history carried over).
TEST(NeighborList, ContactHistorySurvivesRebuilds) {
  auto run = [](double skin) {
    Reference ref = reference_materials();
    sim::SimulationSettings set;
    set.timestep = 2e-8;
    set.gravity = {0, 0, 0};
    set.skin = skin;
    sim::DemSystem sys(ref.table, set);
    sys.add_particle({0, 0, 0}, {0, 0, 0}, {}, 0.002, ref.glass);
    sys.add_particle({0.0, 0.004001, 0.0}, {0.5, -0.3, 0}, {0, 0, 0}, 0.002, ref.glass);
    for (int k = 0; k < 2000; ++k) sys.step();
    return std::make_pair(sys.particles().velocity(1), sys.diagnostics().neighbor_rebuilds);
  };
  const auto [v_big, rebuilds_big] = run(0.004);   // never rebuilt during contact
  const auto [v_small, rebuilds_small] = run(2e-6);  // rebuilt many times during contact
  EXPECT_GT(rebuilds_small, rebuilds_big + 10);
  EXPECT_NEAR(v_small.x, v_big.x, 1e-12);
  EXPECT_NEAR(v_small.y, v_big.y, 1e-12);
}

// Between builds, ballistic flight forgets the springs of separated pairs as
// a build would (DemSystem::forget_separated_springs): the forget clears
// exactly what a build drops, so a forget followed by a build is that build.
TEST(NeighborList, ForgettingSeparatedPairsDropsWhatABuildDrops) {
  auto p = random_cloud(3000, 5);
  sim::NeighborList built;
  const double skin = 0.0004;
  built.build(p, skin, 1);
  const std::size_t m = built.pairs();
  ASSERT_GT(m, 100u);
  std::size_t touching = 0;
  for (std::size_t k = 0; k < m; ++k) {
    built.shear_x[k] = 1e-6 * (k + 1); built.shear_y[k] = -2e-6 * (k + 1); built.shear_z[k] = 3e-7 * (k + 1);
    built.normal_ref[k] = 0.01 * (k + 1);
    built.touching[k] = (k * 7919) % 3 == 0;
    touching += built.touching[k];
  }
  sim::NeighborList forgot = built;
  forgot.forget_separated();
  for (std::size_t k = 0; k < m; ++k) {
    const bool keep = built.touching[k] != 0;
    EXPECT_EQ(forgot.shear_x[k], keep ? built.shear_x[k] : 0.0) << k;
    EXPECT_EQ(forgot.shear_y[k], keep ? built.shear_y[k] : 0.0) << k;
    EXPECT_EQ(forgot.shear_z[k], keep ? built.shear_z[k] : 0.0) << k;
    EXPECT_EQ(forgot.normal_ref[k], keep ? built.normal_ref[k] : 0.0) << k;
  }
  // The grains move a little (inside the skin): a build with and without the
  // forget before it carries the same history.
  for (std::size_t i = 0; i < p.size(); ++i) p.x[i] += 1e-5 * ((i % 5) - 2.0);
  built.build(p, skin, 1);
  forgot.build(p, skin, 1);
  ASSERT_EQ(built.pairs(), forgot.pairs());
  std::size_t kept = 0;
  for (std::size_t k = 0; k < built.pairs(); ++k) {
    EXPECT_EQ(built.shear_x[k], forgot.shear_x[k]) << k;
    EXPECT_EQ(built.normal_ref[k], forgot.normal_ref[k]) << k;
    kept += built.shear_x[k] != 0.0;
  }
  EXPECT_GT(kept, touching / 2);  // most touching pairs are still in the list, with their springs
}

}  // namespace
