// The threads that run the DEM team: chosen from measured step times (a fake
// clock here, so every case is exact), and with no effect on the results.
#include <gtest/gtest.h>

#include <cstring>

#include "../support.hpp"
#include "sim/neighbor_list.hpp"
#include "sim/worker_choice.hpp"

using namespace rigtest;

namespace {

// Steps `count` steps whose length is step_seconds(workers), from `now`.
template <class F>
double advance(sim::WorkerChoice& c, double now, int team, int count, F&& step_seconds) {
  for (int s = 0; s < count; ++s) now += step_seconds(c.at_step(now, team));
  return now;
}

}  // namespace

// A loaded machine: the team's steps take 17x those of one thread (a
// CPU-bound job shares a core). The one-thread trial comes first, and the
// team's trial is cut after a few steps; one thread is held, and the next
// trials wait longer (the machine stays busy): over 100 s of work the run is
// within 2% of one thread throughout.
TEST(WorkerChoice, ASlowTeamIsDroppedForOneThread) {
  sim::WorkerChoice c;
  const auto cost = [](int w) { return w == 1 ? 1e-3 : 17e-3; };
  double now = advance(c, 0.0, 2, 2, cost);
  EXPECT_EQ(c.phase(), sim::WorkerChoice::Phase::One);
  now = advance(c, now, 2, 300, cost);
  EXPECT_EQ(c.trials(), 1);
  EXPECT_EQ(c.phase(), sim::WorkerChoice::Phase::Hold);
  EXPECT_EQ(c.workers(), 1);
  EXPECT_NEAR(c.team_step_seconds(), 17e-3, 1e-12);
  EXPECT_NEAR(c.one_step_seconds(), 1e-3, 1e-12);
  const int steps = 100000;
  sim::WorkerChoice fresh;
  const double total = advance(fresh, 0.0, 2, steps, cost);
  EXPECT_LT(total, 1.02 * steps * 1e-3);
  EXPECT_GE(fresh.trials(), 2);  // tried again, but rarely
}

TEST(WorkerChoice, AFasterTeamIsKept) {
  sim::WorkerChoice c;
  const auto cost = [](int w) { return w == 1 ? 1e-3 : 0.6e-3; };
  advance(c, 0.0, 2, 1000, cost);
  EXPECT_EQ(c.phase(), sim::WorkerChoice::Phase::Hold);
  EXPECT_EQ(c.workers(), 2);
}

// A team whose worker has been idle: its first step pays the worker's wake-up
// (1.3 ms, as bench/threads/wake_after_idle.cpp measures on a 2-core VM), then
// it runs 1.5x faster than one thread (80 us per step, a 2000-grain filling
// bed). Timed from its first step, the trial is cut as a
// clear loss and one thread is held for longer and longer; timed after the
// untimed steps, the team is kept.
TEST(WorkerChoice, AWorkerWakingFromIdleDoesNotLoseTheTrial) {
  constexpr double kOne = 80e-6, kTeam = kOne / 1.5;
  constexpr double kWake = 1.3e-3;  // extra cost of the team's first step
  for (const int warmup : {0, 3}) {
    sim::WorkerChoice::Settings s;
    s.warmup_steps = warmup;
    sim::WorkerChoice c(s);
    int previous = 1, since_switch = 0;
    const auto cost = [&](int w) {
      since_switch = w == previous ? since_switch + 1 : 0;
      previous = w;
      return w == 1 ? kOne : kTeam + (since_switch == 0 ? kWake : 0.0);
    };
    double now = 0.0, team_time = 0.0;
    for (int step = 0; step < 200000; ++step) {
      const double dt = cost(c.at_step(now, 2));
      if (c.workers() == 2) team_time += dt;
      now += dt;
    }
    if (warmup == 0) {
      EXPECT_LT(team_time, 0.05 * now) << "timed from the first step, the team loses";
    } else {
      EXPECT_GT(team_time, 0.9 * now) << "with untimed steps, the team is kept";
      EXPECT_LT(now, 200000 * kTeam * 1.05);
    }
  }
}

// Held choices are measured again: after the hold, and at once when the held
// choice's step time jumps between two windows (the machine became busy) but
// not when it drifts (a bed that grows makes every step a little dearer).
TEST(WorkerChoice, TrialsAgainAfterTheHoldAndWhenTheLoadChanges) {
  sim::WorkerChoice::Settings s;
  sim::WorkerChoice c(s);
  bool busy = false;
  double drift = 1.0;
  const auto cost = [&](int w) { return drift * (w == 1 ? 1e-3 : (busy ? 10e-3 : 0.6e-3)); };
  double now = advance(c, 0.0, 2, 1000, cost);
  ASSERT_EQ(c.workers(), 2);
  ASSERT_EQ(c.trials(), 1);
  // Quiet machine, steps 40% dearer over the hold: the next trials come
  // after the hold, not before.
  const double held_from = now;
  while (c.trials() == 1) {
    drift = 1.0 + 0.4 * (now - held_from) / s.hold_seconds;
    now = advance(c, now, 2, 1, cost);
  }
  EXPECT_GT(now - held_from, s.hold_seconds);
  EXPECT_EQ(c.workers(), 2);
  // The machine becomes busy during a hold: one thread within a second.
  busy = true;
  const double busy_from = now;
  while (c.workers() != 1 || c.phase() != sim::WorkerChoice::Phase::Hold) now = advance(c, now, 2, 1, cost);
  EXPECT_LT(now - busy_from, 1.0);
  EXPECT_EQ(c.trials(), 3);
}

// A team of one needs no trial; a new team (more grains: more threads pay)
// starts the trials again.
TEST(WorkerChoice, ATeamOfOneRunsOnOneThreadAndANewTeamIsTried) {
  sim::WorkerChoice c;
  const auto cost = [](int) { return 1e-3; };
  double now = advance(c, 0.0, 1, 500, cost);
  EXPECT_EQ(c.workers(), 1);
  EXPECT_EQ(c.trials(), 0);
  EXPECT_EQ(c.at_step(now, 2), 1);
  EXPECT_EQ(c.phase(), sim::WorkerChoice::Phase::One);
}

namespace {

std::vector<double> agitated_bed(int team, int (*workers)(int), bool shortcuts, int steps) {
  sim::SimulationSettings set;
  set.threads = team;
  if (shortcuts) {
    set.shortcuts.sleeping = set.shortcuts.ballistic = set.shortcuts.adaptive_timestep = true;
    set.shortcuts.max_timestep = 5e-7;
  }
  return agitated_tube_bed(set, steps, workers);
}

}  // namespace

// The team fixes the results: a team of two run by one thread, by two, or by
// one and two alternating every 97 steps gives the same state bit for bit
// (positions, velocities, spins, forces and the wall tallies), brute force and
// with the grain-state shortcuts. (A team of one differs from a team of two
// in rounding: the seam rows' sums are added in another order.)
TEST(WorkerChoice, ResultsDependOnTheTeamNotOnTheThreadsThatRunIt) {
  for (bool shortcuts : {false, true}) {
    const auto two = agitated_bed(2, [](int) { return 2; }, shortcuts, 800);
    const auto one = agitated_bed(2, [](int) { return 1; }, shortcuts, 800);
    const auto mixed = agitated_bed(2, [](int k) { return (k / 97) % 2 ? 1 : 2; }, shortcuts, 800);
    EXPECT_TRUE(same_bits(two, one)) << "shortcuts " << shortcuts;
    EXPECT_TRUE(same_bits(two, mixed)) << "shortcuts " << shortcuts;
    const auto solo = agitated_bed(1, [](int) { return 1; }, shortcuts, 800);
    EXPECT_FALSE(same_bits(two, solo)) << "a team of one is a different sum order; the test would not see a lost split";
  }
}

// The skin is fixed by the grains of the first list build (10% of the largest
// diameter), not by an empty system: a system stepped empty and then given
// grains lists pairs up to ri + rj + 0.4 mm for 4 mm grains.
TEST(Skin, ChosenFromTheGrainsNotFromAnEmptySystem) {
  Reference ref = reference_materials();
  sim::SimulationSettings set;
  set.timestep = 5e-7;
  sim::DemSystem sys(ref.table, set);
  sys.add_wall(plane("base", {0, 0, 0}, {0, 0, 1}, ref.steel));
  sys.run(10);  // no grains yet: nothing to choose from
  sys.add_particle({0, 0, 0.01}, {}, {}, 0.002, ref.glass);
  sys.add_particle({0.0043, 0, 0.01}, {}, {}, 0.0015, ref.glass);
  sys.step();
  ASSERT_TRUE(sys.settings().skin.has_value());
  EXPECT_DOUBLE_EQ(*sys.settings().skin, sim::automatic_skin(0.004));
  EXPECT_DOUBLE_EQ(sim::automatic_skin(0.004), 4e-4);
}
