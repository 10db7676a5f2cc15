// The persistent team (sim/thread_team.hpp): every worker runs its share once
// per run, a barrier orders what comes before it in every thread before what
// comes after it in any, an exception reaches the caller, and an idle team
// takes no CPU.
#include "sim/thread_team.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <ctime>
#include <stdexcept>
#include <thread>
#include <vector>

namespace {

TEST(ThreadTeam, EachWorkerRunsItsShareOncePerRun) {
  sim::ThreadTeam team;
  std::vector<int> hits(3, 0);
  for (int r = 0; r < 3000; ++r) {
    const int nw = 1 + r % 3;
    team.run(nw, [&](int w, int n) {
      EXPECT_EQ(n, nw);
      ++hits[w];
    });
  }
  // Runs of 1, 2 and 3 threads in turn: thread w is in (3 - w) of every 3.
  EXPECT_EQ(hits[0], 3000);
  EXPECT_EQ(hits[1], 2000);
  EXPECT_EQ(hits[2], 1000);
}

TEST(ThreadTeam, ABarrierSeparatesWhatComesBeforeFromWhatComesAfter) {
  sim::ThreadTeam team;
  constexpr int n = 2, rounds = 2000;
  std::vector<int> a(n, 0), seen(n, 0);
  int wrong = 0;
  for (int r = 1; r <= rounds; ++r) {
    team.run(n, [&](int w, int) {
      a[w] = r;
      team.barrier();
      // After the barrier every thread's write of this round is visible.
      if (a[(w + 1) % n] != r) ++seen[w];
      team.barrier();
    });
  }
  for (int s : seen) wrong += s;
  EXPECT_EQ(wrong, 0);
}

TEST(ThreadTeam, ABarrierInARunOfOneThreadReturnsAfterARunOfTwo) {
  sim::ThreadTeam team;
  int calls = 0;
  team.run(2, [&](int w, int) {
    team.barrier();
    if (w == 0) ++calls;
  });
  team.run(1, [&](int, int n) {
    EXPECT_EQ(n, 1);
    team.barrier();  // must not wait for the second thread of the last run
    ++calls;
  });
  EXPECT_EQ(calls, 2);
}

TEST(ThreadTeam, AnExceptionInAWorkerReachesTheCaller) {
  sim::ThreadTeam team;
  EXPECT_THROW(team.run(2, [](int w, int) { if (w == 1) throw std::runtime_error("worker"); }), std::runtime_error);
  // The team still works afterwards.
  std::atomic<int> sum{0};
  team.run(2, [&](int w, int) { sum += w + 1; });
  EXPECT_EQ(sum.load(), 3);
}

TEST(ThreadTeam, AnIdleTeamBlocksInsteadOfSpinning) {
  sim::ThreadTeam team;
  team.run(2, [](int, int) {});
  // The worker spins for well under a millisecond after a run, then blocks:
  // over 0.3 s of idling the process uses a small fraction of that in CPU.
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const std::clock_t c0 = std::clock();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const double cpu = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
  EXPECT_LT(cpu, 0.03);
}

}  // namespace
