// What the first run of the team costs after its worker has been idle: the
// worker spins briefly, then blocks (sim/thread_team.cpp), and on a VM an idle
// vCPU may be halted by the host, so the first run after a pause can cost far
// more than a run of a busy team. A run with an empty body after 0 to 1000 ms
// of idling, 15 times each; median and largest. Build and run:
//   g++ -O2 -std=c++20 -I. bench/threads/wake_after_idle.cpp sim/thread_team.cpp -o /tmp/wake -pthread && /tmp/wake
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <thread>
#include <vector>

#include "sim/thread_team.hpp"

int main() {
  using Clock = std::chrono::steady_clock;
  sim::ThreadTeam team;
  volatile int sink = 0;
  team.run(2, [&](int w, int) { sink = sink + w; });
  for (const int idle_ms : {0, 1, 10, 100, 1000}) {
    std::vector<double> us;
    for (int i = 0; i < 15; ++i) {
      if (idle_ms > 0) std::this_thread::sleep_for(std::chrono::milliseconds(idle_ms));
      const auto t0 = Clock::now();
      team.run(2, [&](int w, int) { sink = sink + w; });
      us.push_back(std::chrono::duration<double>(Clock::now() - t0).count() * 1e6);
    }
    std::sort(us.begin(), us.end());
    std::printf("idle %4d ms before the run: median %8.1f us, largest %8.1f us\n", idle_ms, us[us.size() / 2], us.back());
  }
}
