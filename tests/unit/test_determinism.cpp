// Threads: repeated 2-thread runs are bit-identical; 1 and 2 threads agree to
// rounding over a short run (granular dynamics amplifies rounding later on).
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <omp.h>

#include "../support.hpp"

using namespace rigtest;

namespace {

std::vector<double> pour(int threads, int steps, int sort_every = 0, bool scrambled = false,
                         std::size_t* first_moved = nullptr, bool shortcuts = false) {
  Reference ref = reference_materials();
  sim::SimulationSettings set;
  set.timestep = 5e-7;
  set.threads = threads;
  if (sort_every > 0) set.sort_every = sort_every;
  if (shortcuts) {  // the grain-state variant of the step (nothing is slow enough to sleep here)
    set.shortcuts.sleeping = set.shortcuts.ballistic = set.shortcuts.adaptive_timestep = true;
    set.shortcuts.max_timestep = 5e-7;
  }
  sim::DemSystem sys(ref.table, set);
  sys.add_wall(plane("base", {0, 0, 0}, {0, 0, 1}, ref.steel));
  sys.add_wall(cylinder("tube", 0.026, ref.pmma));
  std::uint64_t s = 3;
  auto uni = [&] { s = s * 6364136223846793005ULL + 1442695040888963407ULL; return (s >> 11) * (1.0 / 9007199254740992.0) - 0.5; };
  struct Seed { common::Vec3 x, v; };
  std::vector<Seed> grains;
  for (int iz = 0; iz < 8; ++iz)
    for (int ix = -5; ix <= 5; ++ix)
      for (int iy = -5; iy <= 5; ++iy)
        if (std::hypot(ix, iy) * 0.0041 < 0.0235)
          grains.push_back({{ix * 0.0041, iy * 0.0041, 0.0021 + iz * 0.0041}, {uni(), uni(), uni()}});
  // Scrambled: added in an order unrelated to space (as grains poured over time).
  if (scrambled)
    for (std::size_t k = grains.size() - 1; k > 0; --k) std::swap(grains[k], grains[(k * 7919 + 13) % (k + 1)]);
  for (const Seed& g : grains) sys.add_particle(g.x, g.v, {}, 0.002, ref.glass);
  sys.run(steps);
  const auto& p = sys.particles();
  // By grain id, whatever the arrays' order.
  std::vector<std::size_t> at(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) at[p.id[i]] = i;
  if (first_moved) {
    *first_moved = p.size();
    for (std::size_t i = 0; i < p.size() && *first_moved == p.size(); ++i)
      if (p.id[i] != static_cast<std::int64_t>(i)) *first_moved = i;
  }
  std::vector<double> state;
  for (const auto* v : {&p.x, &p.y, &p.z, &p.vx, &p.vy, &p.vz, &p.wx, &p.wy, &p.wz})
    for (std::size_t k = 0; k < p.size(); ++k) state.push_back((*v)[at[k]]);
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

// The same with the grain-state variant of the step (sleeping, ballistic
// flight and the adaptive step on). A team of two splits the grains: each
// thread adds its rows' pairs into its own grains and buffers only the rows
// that reach the other's. A pair lost or counted twice at the seam would move
// the grains there by far more than rounding.
TEST(Determinism, TwoThreadsWithGrainStatesMatchOneThread) {
  const int steps = 3000;
  const auto a = pour(2, steps, 0, false, nullptr, true), b = pour(2, steps, 0, false, nullptr, true),
             c = pour(1, steps, 0, false, nullptr, true);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(double)), 0);
  const std::size_t n = (a.size() - 2) / 9;
  double dx = 0.0, dv = 0.0;
  for (std::size_t k = 0; k < 3 * n; ++k) dx = std::max(dx, std::fabs(a[k] - c[k]));          // m
  for (std::size_t k = 3 * n; k < 6 * n; ++k) dv = std::max(dv, std::fabs(a[k] - c[k]));      // m/s
  EXPECT_LT(dx, 1e-12);
  EXPECT_LT(dv, 1e-8);
  EXPECT_NEAR(a.back(), c.back(), 1e-9 * std::fabs(c[a.size() - 2]) + 1e-9);
}

// A team of two sums each thread's wall contacts (force, torque, contact
// count, height bins) and adds the parts in thread order: the tube's tally
// must be the one-thread tally to rounding, bin by bin. Ten layers of grains,
// each with a ring pressed 20 um into the tube, evaluated at once (the
// contacts last about 40 steps).
sim::WallTally tube_tally_of_pressed_rings(int threads) {
  const Reference ref = reference_materials();
  sim::SimulationSettings set;
  set.timestep = 5e-7;
  set.threads = threads;
  set.shortcuts.sleeping = set.shortcuts.ballistic = set.shortcuts.adaptive_timestep = true;
  set.shortcuts.max_timestep = 5e-7;
  sim::DemSystem sys(ref.table, set);
  const double R = 0.002, tube_r = 0.026;
  sys.add_wall(plane("base", {0, 0, 0}, {0, 0, 1}, ref.steel));
  sim::Wall tube = cylinder("tube", tube_r, ref.pmma);
  tube.enable_height_bins(0.0, 0.0041, 10);
  sys.add_wall(tube);
  for (int iz = 0; iz < 10; ++iz) {
    const double z = R + 0.0001 + iz * 0.0041;
    for (int k = 0; k < 12; ++k) {  // the ring, 20 um into the tube
      const double a = k * M_PI / 6 + 0.1 * iz, rho = tube_r - R + 2e-5;
      sys.add_particle({rho * std::cos(a), rho * std::sin(a), z}, {}, {}, R, ref.glass);
    }
    for (int ix = -3; ix <= 3; ++ix)  // and the grains inside it, off the tube
      for (int iy = -3; iy <= 3; ++iy)
        if (std::hypot(ix, iy) * 0.0041 < 0.017) sys.add_particle({ix * 0.0041, iy * 0.0041, z}, {}, {}, R, ref.glass);
  }
  sys.run(3);
  return sys.walls()[1].tally;
}

TEST(Determinism, TwoThreadWallTallyMatchesOneThread) {
  const sim::WallTally two = tube_tally_of_pressed_rings(2), one = tube_tally_of_pressed_rings(1);
  EXPECT_EQ(one.contacts, 120);
  EXPECT_EQ(two.contacts, one.contacts);
  // Rounding of sums whose terms (the radial forces) are far larger than the
  // net force: relative to their total.
  double radial = 0.0;
  for (double f : one.bin_normal_force) radial += f;
  const double scale = 1e-12 * radial;
  EXPECT_NEAR(two.force.x, one.force.x, scale);
  EXPECT_NEAR(two.force.y, one.force.y, scale);
  EXPECT_NEAR(two.force.z, one.force.z, scale);
  EXPECT_NEAR(two.torque.x, one.torque.x, 0.05 * scale);  // lever arms up to 0.05 m
  EXPECT_NEAR(two.torque.y, one.torque.y, 0.05 * scale);
  ASSERT_EQ(two.bin_force.size(), 10u);
  for (std::size_t b = 0; b < one.bin_force.size(); ++b) {
    EXPECT_GT(one.bin_normal_force[b], 0.0) << "bin " << b;  // each layer's ring presses on the tube
    EXPECT_NEAR(two.bin_force[b].z, one.bin_force[b].z, scale) << "bin " << b;
    EXPECT_NEAR(two.bin_normal_force[b], one.bin_normal_force[b], 1e-12 * one.bin_normal_force[b]) << "bin " << b;
  }
}

// Renumbering the grains in cell order (for memory locality) moves every
// grain's contact history with it: the run differs from the unsorted one only
// by the order of its force sums, i.e. to rounding over a short run.
TEST(Determinism, SortingGrainsByCellChangesOnlyTheOrderOfSums) {
  const int steps = 3000;
  std::size_t moved = 0;
  const auto plain = pour(1, steps, 0, true), sorted = pour(1, steps, 1, true, &moved);
  EXPECT_LT(moved, 10u);  // the arrays really were renumbered
  ASSERT_EQ(plain.size(), sorted.size());
  const std::size_t n = (plain.size() - 2) / 9;
  double dx = 0.0, dw = 0.0;
  for (std::size_t k = 0; k < 3 * n; ++k) dx = std::max(dx, std::fabs(plain[k] - sorted[k]));            // m
  for (std::size_t k = 6 * n; k < 9 * n; ++k) dw = std::max(dw, std::fabs(plain[k] - sorted[k]));        // rad/s
  EXPECT_LT(dx, 1e-12);
  EXPECT_LT(dw, 1e-6);  // spins: the tangential springs (history) were carried over
  EXPECT_NEAR(plain.back(), sorted.back(), 1e-9 * std::fabs(plain[plain.size() - 2]) + 1e-9);
}

// If the runtime gives fewer threads than asked (here: a nested region with
// nesting off gives one thread), that thread runs every block of the team and
// the result is the team's: that of a 2-thread run, bit for bit.
TEST(Determinism, FewerThreadsThanAskedGiveTheTeamsResult) {
  omp_set_max_active_levels(1);
  std::vector<double> nested;
#pragma omp parallel num_threads(2)
  {
#pragma omp single
    nested = pour(2, 300);
  }
  const auto two = pour(2, 300);
  ASSERT_EQ(nested.size(), two.size());
  EXPECT_EQ(std::memcmp(nested.data(), two.data(), two.size() * sizeof(double)), 0);
}

}  // namespace

// The pair kernel runs the contact law on many contacts at once (wide_law);
// with four_wide_contacts off, the one-pair-at-a-time loop runs the same law
// on one.
// On a polydisperse cluster of two grain materials (so lanes mix pair kinds,
// and contact counts are rarely a multiple of four) both must integrate to
// the same state to rounding, brute force and with the sleeping and
// adaptive-step shortcuts (whose reference loads and step bound the kernel
// keeps; the sleep speed is one no grain can meet, so all stay awake), and
// once more with thresholds that put many grains to sleep and wake them. With
// one grain material the kernel takes the one pair kind's coefficients
// without a per-contact lookup; that case is run too.
namespace {
// shortcuts: 0 none, 1 sleeping (nothing sleeps) and adaptive step, 2 the same
// with thresholds that put grains to sleep and wake them again within the run
// (the kernel then leaves the rows near a sleeping grain to the one-pair loop).
std::vector<double> cluster(sim::ContactLaw law, bool four_wide, int shortcuts, int steps, bool one_material = false,
                            std::int64_t* sleeps = nullptr, bool tube = false) {
  Reference ref = reference_materials();
  sim::SimulationSettings set;
  set.timestep = 2e-7;
  set.law = law;
  set.threads = 1;
  set.four_wide_contacts = four_wide;
  // The skin the comparison was calibrated with (20% of the smallest radius):
  // where rounding differs (a sanitizer build fuses other multiply-adds), the
  // sleeping variant amplifies it, and the list builds' timing decides by how much.
  set.skin = 3.8e-4;
  if (shortcuts > 0) {
    set.shortcuts.sleeping = true;
    set.shortcuts.sleep_speed = 0.0;  // nothing ever sleeps
    set.shortcuts.adaptive_timestep = true;
    set.shortcuts.max_timestep = 4e-7;
  }
  if (shortcuts == 2) {
    set.shortcuts.sleep_speed = 0.5;  // m/s: the slower grains of the cluster
    set.shortcuts.sleep_acceleration = 1e4;
    set.shortcuts.sleep_time = 4e-6;  // about 10 steps
  }
  sim::DemSystem sys(ref.table, set);
  sys.add_wall(plane("base", {0, 0, 0}, {0, 0, 1}, ref.steel));
  if (tube) {
    // Around the cluster's centre: the grains at the corners of its square
    // press into the tube (normals in every direction of the plane).
    sim::Wall t = cylinder("tube", 0.0192, ref.pmma);
    t.point = {3 * 0.00405, 3 * 0.00405, 0.0};
    sys.add_wall(t);
  }
  std::uint64_t s = 11;
  auto uni = [&] { s = s * 6364136223846793005ULL + 1442695040888963407ULL; return (s >> 11) * (1.0 / 9007199254740992.0) - 0.5; };
  for (int iz = 0; iz < 6; ++iz)
    for (int ix = 0; ix < 7; ++ix)
      for (int iy = 0; iy < 7; ++iy) {
        const double r = 0.0019 + 0.0002 * (uni() + 0.5);
        // Spacing 4.05 mm: about a third of the neighbours overlap, by up to 8%.
        sys.add_particle({ix * 0.00405, iy * 0.00405, 0.0022 + iz * 0.00405}, {uni(), uni(), uni()},
                         {200 * uni(), 200 * uni(), 200 * uni()}, r,
                         (ix + iy + iz) % 3 == 0 && !one_material ? ref.steel : ref.glass);
      }
  sys.run(steps);
  if (sleeps) *sleeps = sys.diagnostics().sleeps;
  const auto& p = sys.particles();
  std::vector<double> state;
  for (const auto* v : {&p.x, &p.y, &p.z, &p.vx, &p.vy, &p.vz, &p.wx, &p.wy, &p.wz}) state.insert(state.end(), v->begin(), v->end());
  state.push_back(sys.time());
  return state;
}
}  // namespace

namespace {
// The largest difference of two cluster states (x, y, z, v, w of every grain),
// in mm, m/s and 100 rad/s.
double largest_scaled_difference(const std::vector<double>& a, const std::vector<double>& b) {
  const std::size_t n = a.size() / 9;
  double worst = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    const double scale = k < 3 * n ? 1e-3 : (k < 6 * n ? 1.0 : 100.0);
    worst = std::max(worst, std::fabs(a[k] - b[k]) / scale);
  }
  return worst;
}
}  // namespace

TEST(Determinism, FourWidePairKernelEqualsTheScalarLaw) {
  for (bool one_material : {false, true})
  for (int shortcuts : {0, 1, 2}) {
    for (auto law : {sim::ContactLaw::Liggghts, sim::ContactLaw::Corrected}) {
      std::int64_t sleeps = 0;
      const auto a = cluster(law, true, shortcuts, 400, one_material, &sleeps),
                 b = cluster(law, false, shortcuts, 400, one_material);
      if (shortcuts == 2) {
        EXPECT_GT(sleeps, 10) << "grains did not fall asleep";
      }
      ASSERT_EQ(a.size(), b.size());
      const std::size_t n = a.size() / 9;
      // The same operations in the same order, but the compiler fuses
      // multiply-adds differently in the scalar and the vector code:
      // rounding-level differences (1e-11 of a contact's normal force where
      // the overlap is a difference of two distances), which 400 steps of
      // collisions leave at 1e-11 to 1e-10 (of 1 mm, 1 m/s, 100 rad/s), and
      // the sleeping variant's wake decisions amplify to a few 1e-10.
      const double worst = largest_scaled_difference(a, b);
      std::printf("law %d, shortcuts %d, one material %d: largest difference %.3g (bit for bit: %s), %lld sleeps\n",
                  static_cast<int>(law), shortcuts, static_cast<int>(one_material), worst,
                  std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0 ? "yes" : "no", static_cast<long long>(sleeps));
      EXPECT_LT(worst, shortcuts == 2 ? 1e-9 : 1e-10) << "law " << static_cast<int>(law) << ", shortcuts " << shortcuts
                                                      << ", one material " << one_material;
      // The grains did collide: velocities changed by far more than rounding.
      const auto c = cluster(law, true, shortcuts, 0, one_material);
      double moved = 0.0;
      for (std::size_t k = 3 * n; k < 6 * n; ++k) moved = std::max(moved, std::fabs(a[k] - c[k]));
      EXPECT_GT(moved, 0.01) << "the cluster did not collide";
    }
  }
}

// The wall loop runs the wide law too (wide_wall_law, with R* = r_i,
// m* = m_i): the cluster in a tube that its corner grains press into, the
// wide loops against one contact at a time. Not bit for bit (the compiler
// fuses multiply-adds differently in the two), so to rounding, 400 steps of
// collisions later. And the tube did push.
TEST(Determinism, FourWideWallLoopEqualsTheScalarLaw) {
  for (int shortcuts : {0, 1, 2})
    for (auto law : {sim::ContactLaw::Liggghts, sim::ContactLaw::Corrected}) {
      const auto a = cluster(law, true, shortcuts, 400, false, nullptr, true),
                 b = cluster(law, false, shortcuts, 400, false, nullptr, true);
      ASSERT_EQ(a.size(), b.size());
      const std::size_t n = a.size() / 9;
      const double worst = largest_scaled_difference(a, b);
      const bool same = std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
      std::printf("tube, law %d, shortcuts %d: largest difference %.3g (bit for bit: %s)\n", static_cast<int>(law),
                  shortcuts, worst, same ? "yes" : "no");
      EXPECT_LT(worst, 1e-10) << "law " << static_cast<int>(law) << ", shortcuts " << shortcuts;
      // The tube changed the corner grains' motion by far more than rounding.
      const auto c = cluster(law, true, shortcuts, 400);
      double moved = 0.0;
      for (std::size_t k = 3 * n; k < 6 * n; ++k) moved = std::max(moved, std::fabs(a[k] - c[k]));
      EXPECT_GT(moved, 0.01) << "the tube did not push";
    }
}
