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
  double calm_from = -1.0;  // nine grains in ten asleep from then on for 50 ms (sleeping only)
};

// The static-balance bed (150 grains in a tube hanging 0.5 mm above the base),
// relaxed for 0.4 s (a sleeping one until it sleeps, see below) and averaged
// over 20 ms.
Bed settle_bed(const sim::Shortcuts& sc, double restitution = 0.3, std::uint64_t seed = 99) {
  Reference ref = reference_materials();
  ref.table.set_interaction(ref.glass, ref.glass, {0.4, restitution});
  ref.table.set_interaction(ref.glass, ref.steel, {0.45, restitution});
  ref.table.set_interaction(ref.glass, ref.pmma, {0.3, restitution});
  sim::SimulationSettings set;
  set.gravity = {0, 0, -9.81};
  const double R = kBedGrainRadius;
  const sim::TimestepBound b = sim::timestep_bound(ref.table, {{ref.glass, R}}, {ref.steel, ref.pmma}, 1.5);
  set.timestep = b.recommended;
  set.shortcuts = sc;
  if (sc.adaptive_timestep) set.shortcuts.max_timestep = b.stable;
  sim::DemSystem sys(ref.table, set);
  add_static_balance_bed(sys, ref, seed);
  Bed bed;
  for (double m : sys.particles().mass) bed.weight += m * 9.81;
  while (sys.time() < 0.4) sys.step();
  // A sleeping bed relaxes on until nine grains in ten have slept for 50 ms
  // on end (at most 3 s): how long a bed of 150 grains takes to come to rest
  // depends on the realization (the rounding of another build or kernel),
  // not on the shortcut. Some realizations reach nine in ten asleep while a
  // few grains still creep, and wake half the bed again.
  if (sc.sleeping) {
    double calm_since = -1.0;
    while (sys.time() < 3.0 && !(calm_since >= 0.0 && sys.time() - calm_since >= 0.05)) {
      sys.step();
      const bool calm = sys.diagnostics().asleep > sys.particles().size() * 9 / 10;
      if (!calm) calm_since = -1.0;
      else if (calm_since < 0.0) calm_since = sys.time();
    }
    bed.calm_from = calm_since;
  }
  int n = 0;
  const double averaging_end = sys.time() + 0.02;
  while (sys.time() < averaging_end) {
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

// The wall's share of this bed differs from one realization to the next by
// about 3% of the weight (seeds 95 to 101 of its initial offsets: -1.2% to
// +8.4%). Once a few grains sleep, a sleeping run is another realization
// whose wall share can differ from its brute-force twin by a percent (the
// sanitizer build's rounding gave 1.5% for seed 99, the release build
// 0.04%). So over three realizations: the static balance of each, the bed
// really asleep, each wall share within 2% of the weight of its brute-force
// twin, and no bias: the mean difference within 1% of the weight (looser
// sleep thresholds, 2 mm/s and 1 g, froze one 2.3% of the weight off). (A bed
// that sleeps may wake in part during the 20 ms average; seed 98 ends with
// 125 of 150 asleep.)
TEST(Shortcuts, SleepingBedKeepsStaticBalanceAndWallForce) {
  sim::Shortcuts sc;
  sc.sleeping = true;
  double mean_difference = 0.0, weight = 0.0;
  const std::uint64_t seeds[] = {97, 99, 101};
  for (std::uint64_t seed : seeds) {
    const Bed brute = settle_bed({}, 0.3, seed);
    const Bed sleepy = settle_bed(sc, 0.3, seed);
    std::printf("seed %d: brute: base %.6g N, wall %.6g N; sleeping: base %.6g N, wall %.6g N, nine in ten asleep from %.3f s, %zu of %zu at the end; weight %.6g N\n",
                static_cast<int>(seed), brute.base, brute.wall, sleepy.base, sleepy.wall, sleepy.calm_from, sleepy.asleep,
                sleepy.grains, brute.weight);
    EXPECT_GE(sleepy.calm_from, 0.0) << seed;  // the settled bed really sleeps (nine in ten for 50 ms)
    EXPECT_NEAR(sleepy.base + sleepy.wall, sleepy.weight, 2e-3 * sleepy.weight) << seed;
    EXPECT_NEAR(sleepy.wall, brute.wall, 2e-2 * brute.weight) << seed;
    mean_difference += (sleepy.wall - brute.wall) / 3.0;
    weight = brute.weight;
  }
  std::printf("mean wall difference, sleeping - brute force: %.3g of the weight\n", mean_difference / weight);
  EXPECT_LT(std::fabs(mean_difference), 1e-2 * weight);
}

// A grain dropped 5 cm onto the steel base: with ballistic flight it leaves
// the neighbour list until it is within a skin of the base, flies ballistic
// again once it has rebounded beyond a skin, and its flight and rebound equal
// the integrated ones to rounding (Verlet is exact for gravity). A second
// grain rests on the base 2 cm away; while in flight the dropped grain does
// not decide the list builds (a grain that left the list once counted as a
// listed neighbour of itself and rejoined every step), but the springs of
// separated pairs are still forgotten at the integrated run's builds.
TEST(Shortcuts, BallisticFlightEqualsTheIntegratedDropAndRebound) {
  std::size_t ballistic_at_end = 0;
  std::int64_t rebuilds = 0, forgets = 0;
  auto drop = [&](bool ballistic, std::size_t& max_ballistic) {
    Reference ref = reference_materials();
    sim::SimulationSettings set;
    set.gravity = {0, 0, -9.81};
    set.timestep = 5e-7;
    set.shortcuts.ballistic = ballistic;
    sim::DemSystem sys(ref.table, set);
    sys.add_wall(plane("base", {0, 0, 0}, {0, 0, 1}, ref.steel));
    sys.add_particle({0.001, 0, 0.05}, {0.05, 0, 0}, {}, 0.002, ref.glass);
    sys.add_particle({0.021, 0, 0.002}, {}, {}, 0.002, ref.glass);  // on the base
    max_ballistic = 0;
    while (sys.time() < 0.12) {
      sys.step();
      max_ballistic = std::max(max_ballistic, sys.diagnostics().ballistic);
    }
    ballistic_at_end = sys.diagnostics().ballistic;
    rebuilds = sys.diagnostics().neighbor_rebuilds;
    forgets = sys.diagnostics().spring_forgets;
    return std::make_pair(sys.particles().position(0), sys.particles().velocity(0));
  };
  std::size_t flying_brute = 0, flying = 0;
  const auto brute = drop(false, flying_brute);
  const std::int64_t brute_rebuilds = rebuilds;
  const auto fast = drop(true, flying);
  std::printf("after the rebound: z %.9f vs %.9f m, vz %.9f vs %.9f m/s; list builds %lld vs %lld, and %lld "
              "spring forgets\n", brute.first.z, fast.first.z, brute.second.z, fast.second.z,
              static_cast<long long>(brute_rebuilds), static_cast<long long>(rebuilds), static_cast<long long>(forgets));
  EXPECT_GT(brute_rebuilds, 300);  // one per 0.2 mm of the 5 cm fall and the rebound
  EXPECT_LT(rebuilds, 30);         // only while within a skin of the base
  // Builds and forgets together follow the integrated run's builds.
  EXPECT_NEAR(static_cast<double>(rebuilds + forgets), static_cast<double>(brute_rebuilds), 10.0);
  EXPECT_EQ(flying_brute, 0u);
  EXPECT_EQ(flying, 1u);
  EXPECT_EQ(ballistic_at_end, 1u);  // 2 cm up after the rebound: in flight again
  EXPECT_GT(brute.second.z, 0.5);  // it did rebound (0.8 of ~0.99 m/s)
  EXPECT_NEAR(fast.first.z, brute.first.z, 1e-12);
  EXPECT_NEAR(fast.first.x, brute.first.x, 1e-12);
  EXPECT_NEAR(fast.second.z, brute.second.z, 1e-9);
}

// Two ballistic grains on a collision course join the DEM and collide as
// integrated; a receding one stays ballistic, and so do two that close in
// within a skin but pass 0.2 mm too far apart to touch.
TEST(Shortcuts, BallisticGrainsJoinBeforeTheyCollide) {
  auto collide = [](bool ballistic) {
    Reference ref = reference_materials();
    sim::SimulationSettings set;
    set.gravity = {0, 0, -9.81};
    set.timestep = 5e-7;
    set.shortcuts.ballistic = ballistic;
    sim::DemSystem sys(ref.table, set);
    sys.add_particle({-0.005, 0, 0.1}, {0.5, 0, 0}, {}, 0.002, ref.glass);
    sys.add_particle({0.005, 0.0005, 0.1}, {-0.5, 0, 0}, {}, 0.002, ref.glass);
    sys.add_particle({0.02, 0, 0.1}, {0.5, 0, 0}, {}, 0.002, ref.glass);   // receding from the others
    // Centres 4.2 mm apart at the closest: inside one skin (4.4 mm), no touch.
    sys.add_particle({-0.005, 0, 0.13}, {0.5, 0, 0}, {}, 0.002, ref.glass);
    sys.add_particle({0.005, 0.0042, 0.13}, {-0.5, 0, 0}, {}, 0.002, ref.glass);
    double closest = 1e300;
    std::size_t flying_at_closest = 0;  // ballistic grains when the passing pair is closest (t = 0.01 s)
    while (sys.time() < 0.02) {
      sys.step();
      const auto& p = sys.particles();
      closest = std::min(closest, norm(p.position(3) - p.position(4)));
      if (flying_at_closest == 0 && sys.time() >= 0.01) flying_at_closest = sys.diagnostics().ballistic;
    }
    return std::make_tuple(sys.particles().velocity(0), sys.particles().velocity(1), sys.particles().velocity(3),
                           sys.diagnostics().ballistic, closest, flying_at_closest);
  };
  const auto [b0, b1, b3, nb, cb, mb] = collide(false);
  const auto [f0, f1, f3, nf, cf, mf] = collide(true);
  std::printf("after the collision: v0x %.9f vs %.9f, v1x %.9f vs %.9f m/s; ballistic %zu at the end, %zu when the "
              "passing pair is %.6f mm apart at the closest, v3x %.12f vs %.12f m/s\n",
              b0.x, f0.x, b1.x, f1.x, nf, mf, 1e3 * cf, b3.x, f3.x);
  EXPECT_LT(b0.x, 0.0);  // they did collide and rebound
  EXPECT_NEAR(f0.x, b0.x, 1e-9);
  EXPECT_NEAR(f1.y, b1.y, 1e-9);
  EXPECT_EQ(nb, 0u);
  EXPECT_EQ(mb, 0u);
  // The colliding pair flies again once a skin apart (at t = 0.01 s, 3.5 mm
  // of gap); the receding grain and the passing pair never joined: they came
  // within the skin (4.4 mm) but not within contact (4 mm).
  EXPECT_EQ(mf, 5u);
  EXPECT_EQ(nf, 5u);
  EXPECT_LT(cf, 0.0044);
  EXPECT_NEAR(cf, 0.0042, 1e-9);
  EXPECT_NEAR(cf, cb, 1e-12);
  EXPECT_EQ(f3.x, 0.5);
  EXPECT_EQ(b3.x, 0.5);
}

// Adaptive step on head-on impacts up to 3 m/s: the restitution stays within
// 0.5% and the peak overlap within 1% of the fixed-step run (which matches
// Hertz, see the impact tests), with fewer steps.
TEST(Shortcuts, AdaptiveTimestepKeepsHertzAndRestitution) {
  for (double v : {0.3, 1.0, 3.0}) {
    Reference ref = reference_materials();
    const double R = 0.002;
    const sim::TimestepBound b = sim::timestep_bound(ref.table, {{ref.glass, R}}, {ref.steel}, v);
    auto impact = [&](bool adaptive, long& steps) {
      sim::SimulationSettings set;
      set.gravity = {0, 0, 0};
      set.timestep = b.recommended;
      set.shortcuts.adaptive_timestep = adaptive;
      set.shortcuts.max_timestep = b.stable;
      sim::DemSystem sys(ref.table, set);
      sys.add_wall(plane("base", {0, 0, 0}, {0, 0, 1}, ref.steel));
      sys.add_particle({0, 0, R + 1e-4}, {0, 0, -v}, {}, R, ref.glass);
      double max_overlap = 0.0;
      while (sys.particles().vz[0] < 0.0 || sys.particles().z[0] < R) {
        sys.step();
        max_overlap = std::max(max_overlap, R - sys.particles().z[0]);
      }
      for (int k = 0; k < 10; ++k) sys.step();
      steps = sys.step_count();
      return std::make_pair(sys.particles().vz[0] / v, max_overlap);
    };
    long fixed_steps = 0, adaptive_steps = 0;
    const auto fixed = impact(false, fixed_steps);
    const auto adaptive = impact(true, adaptive_steps);
    const double m = 2500 * 4.0 / 3.0 * M_PI * R * R * R;
    const double hertz = sim::hertz_max_overlap(ref.table.pair(ref.glass, ref.steel).effective_youngs, R, m, v);
    std::printf("%.1f m/s: e fixed %.5f adaptive %.5f (0.8); overlap %.4e / %.4e (Hertz %.4e); steps %ld / %ld\n", v,
                fixed.first, adaptive.first, fixed.second, adaptive.second, hertz, fixed_steps, adaptive_steps);
    EXPECT_NEAR(adaptive.first, 0.8, 0.004);
    EXPECT_NEAR(adaptive.second, fixed.second, 0.01 * fixed.second);
    EXPECT_LT(adaptive.second, hertz);  // damping only lowers the elastic peak
    EXPECT_LT(adaptive_steps, fixed_steps);
  }
}

}  // namespace

// Deep-bed rest: while grains are poured onto a sleeping bed, the grains more
// than the rest depth below its surface ignore wake requests (their contacts
// stay frozen); once the pour is over they wake where their loads changed, and
// the bed carries the whole weight again (base + wall = weight, the static
// balance) without the deep bed having been integrated during the pour.
TEST(Shortcuts, DeepBedRestsDuringThePourAndCarriesTheLoadAfterIt) {
  Reference ref = reference_materials();
  for (int m : {ref.glass, ref.steel, ref.pmma}) ref.table.set_interaction(ref.glass, m, {0.4, 0.3});
  sim::SimulationSettings set;
  set.gravity = {0, 0, -9.81};
  const double R = kBedGrainRadius;
  set.timestep = sim::timestep_bound(ref.table, {{ref.glass, R}}, {ref.steel, ref.pmma}, 1.5).recommended;
  set.shortcuts.sleeping = true;
  sim::DemSystem sys(ref.table, set);
  add_static_balance_bed(sys, ref);
  // Relaxed for 0.4 s, and on until nine grains in ten sleep (at most 1 s: a
  // realization's settling time varies, see settle_bed); times below are
  // counted from then.
  while (sys.time() < 0.4) sys.step();
  while (sys.time() < 1.0 && sys.diagnostics().asleep <= sys.particles().size() * 9 / 10) sys.step();
  const double t0 = sys.time();
  const auto& p = sys.particles();
  double top = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) top = std::max(top, p.z[i] + p.radius[i]);
  const double floor = top - 4 * R;  // two grain diameters below the surface
  std::vector<std::size_t> deep;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (p.z[i] < floor && sys.state(i) == sim::GrainState::Asleep) deep.push_back(i);
  ASSERT_GT(deep.size(), 80u);  // most of the bed sleeps below the floor
  sys.set_wake_floor(floor);
  // Pour: 12 grains dropped from 2 cm above the surface, one every 10 ms.
  const std::int64_t wakes_before = sys.diagnostics().wakes;
  for (int k = 0; k < 12; ++k) {
    const double a = 2.4 * k;
    sys.add_particle({0.005 * std::cos(a), 0.005 * std::sin(a), top + 0.02}, {0, 0, -0.5}, {}, R, ref.glass);
    const double until = sys.time() + 0.01;
    while (sys.time() < until) sys.step();
    for (std::size_t i : deep) ASSERT_EQ(sys.state(i), sim::GrainState::Asleep) << "deep grain " << i << " woke during the pour";
  }
  while (sys.time() < t0 + 0.25) sys.step();  // the last grain lands and rebounds
  for (std::size_t i : deep) ASSERT_EQ(sys.state(i), sim::GrainState::Asleep);
  sys.set_wake_floor(-1e300);  // the pour is over
  std::size_t woken = 0;
  while (sys.time() < t0 + 0.3) {
    sys.step();
    for (std::size_t i : deep) woken += sys.state(i) != sim::GrainState::Asleep;
  }
  EXPECT_GT(woken, 0u);  // the deep bed takes the new load
  EXPECT_GT(sys.diagnostics().wakes, wakes_before);
  while (sys.time() < t0 + 0.6) sys.step();
  double weight = 0.0, base = 0.0, wall = 0.0;
  for (double m : p.mass) weight += m * 9.81;
  int n = 0;
  while (sys.time() < t0 + 0.62) {
    sys.step();
    base -= sys.walls()[0].tally.force.z;
    wall -= sys.walls()[1].tally.force.z;
    ++n;
  }
  base /= n;
  wall /= n;
  std::printf("deep-bed rest: %zu deep grains; after the pour base %.6g N + wall %.6g N against weight %.6g N\n", deep.size(),
              base, wall, weight);
  EXPECT_NEAR(base + wall, weight, 2e-3 * weight);
}
