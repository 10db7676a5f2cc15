// The cost of handing a pass to two threads: an empty OpenMP parallel region
// (fork and join) against a run of the project's persistent team
// (sim/thread_team.hpp), each 10^5 times, three rounds. Build and run:
//   g++ -O2 -std=c++20 -fopenmp -I. bench/threads/handoff.cpp sim/thread_team.cpp -o /tmp/handoff && /tmp/handoff
#include <omp.h>

#include <chrono>
#include <cstdio>

#include "sim/thread_team.hpp"

int main() {
  constexpr int kRuns = 100000;
  volatile int sink = 0;
  auto us_per_run = [](auto&& f) {
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < kRuns; ++i) f();
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / kRuns * 1e6;
  };
  sim::ThreadTeam team;
  for (int round = 0; round < 3; ++round) {
    const double omp = us_per_run([&] {
#pragma omp parallel num_threads(2)
      sink = sink + omp_get_thread_num();
    });
    const double ours = us_per_run([&] { team.run(2, [&](int w, int) { if (w == 0) sink = sink + 1; }); });
    std::printf("round %d: OpenMP fork and join %.2f us, persistent team %.2f us\n", round + 1, omp, ours);
  }
}
