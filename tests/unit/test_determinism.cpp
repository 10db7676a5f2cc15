// Threads: repeated 2-thread runs are bit-identical; 1 and 2 threads agree to
// rounding over a short run (granular dynamics amplifies rounding later on).
#include <gtest/gtest.h>

#include <cstring>
#include <omp.h>

#include "../support.hpp"

using namespace rigtest;

namespace {

std::vector<double> pour(int threads, int steps) {
  Reference ref = reference_materials();
  sim::SimulationSettings set;
  set.timestep = 5e-7;
  set.threads = threads;
  sim::DemSystem sys(ref.table, set);
  sys.add_wall(plane("base", {0, 0, 0}, {0, 0, 1}, ref.steel));
  sys.add_wall(cylinder("tube", 0.026, ref.pmma));
  std::uint64_t s = 3;
  auto uni = [&] { s = s * 6364136223846793005ULL + 1442695040888963407ULL; return (s >> 11) * (1.0 / 9007199254740992.0) - 0.5; };
  for (int iz = 0; iz < 8; ++iz)
    for (int ix = -5; ix <= 5; ++ix)
      for (int iy = -5; iy <= 5; ++iy)
        if (std::hypot(ix, iy) * 0.0041 < 0.0235)
          sys.add_particle({ix * 0.0041, iy * 0.0041, 0.0021 + iz * 0.0041}, {uni(), uni(), uni()}, {}, 0.002, ref.glass);
  sys.run(steps);
  const auto& p = sys.particles();
  std::vector<double> state;
  for (const auto* v : {&p.x, &p.y, &p.z, &p.vx, &p.vy, &p.vz, &p.wx, &p.wy, &p.wz}) state.insert(state.end(), v->begin(), v->end());
  state.push_back(sys.walls()[0].tally.force.z);
  state.push_back(sys.walls()[1].tally.force.z);
  return state;
}

TEST(Determinism, TwoThreadRunsAreBitIdenticalAndMatchOneThread) {
  const int steps = 3000;
  const auto a = pour(2, steps), b = pour(2, steps), c = pour(1, steps);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(double)), 0);
  double worst = 0.0;
  const std::size_t n = (a.size() - 2) / 9;
  for (std::size_t k = 0; k < 3 * n; ++k) worst = std::max(worst, std::fabs(a[k] - c[k]));  // positions, m
  EXPECT_LT(worst, 1e-12);
  EXPECT_NEAR(a.back(), c.back(), 1e-9 * std::fabs(c[a.size() - 2]) + 1e-9);
}

// If the runtime gives fewer threads than asked (here: a nested region with
// nesting off gives a team of one), the work is split over the real team and
// the result is that of a 1-thread run.
TEST(Determinism, FewerThreadsThanAskedGivesTheOneThreadResult) {
  omp_set_max_active_levels(1);
  std::vector<double> nested;
#pragma omp parallel num_threads(2)
  {
#pragma omp single
    nested = pour(2, 300);
  }
  const auto one = pour(1, 300);
  ASSERT_EQ(nested.size(), one.size());
  EXPECT_EQ(std::memcmp(nested.data(), one.data(), one.size() * sizeof(double)), 0);
}

}  // namespace
