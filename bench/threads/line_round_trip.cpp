// What moving data between the two cores costs: a cache line handed back and
// forth through one atomic (the round trip), and a 256 KB block written by the
// other core then updated here (against the same block hot in this core's
// cache). Build and run:
//   g++ -O2 -std=c++20 -pthread bench/threads/line_round_trip.cpp -o /tmp/line_round_trip && /tmp/line_round_trip
#include <atomic>
#include <chrono>
#include <cstdio>
#include <thread>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;

double round_trip_ns(int rounds) {
  alignas(64) static std::atomic<int> flag{0};
  flag = 0;
  std::thread other([&] {
    for (int i = 0; i < rounds; ++i) {
      while (flag.load(std::memory_order_acquire) != 2 * i + 1) {}
      flag.store(2 * i + 2, std::memory_order_release);
    }
  });
  const auto t0 = Clock::now();
  for (int i = 0; i < rounds; ++i) {
    flag.store(2 * i + 1, std::memory_order_release);
    while (flag.load(std::memory_order_acquire) != 2 * i + 2) {}
  }
  const auto t1 = Clock::now();
  other.join();
  return std::chrono::duration<double, std::nano>(t1 - t0).count() / rounds;
}

// Microseconds per update of `buf` after the other core wrote it, and when it is hot here.
std::pair<double, double> block_us(std::vector<double>& buf, int rounds) {
  std::atomic<int> turn{0};
  double cold = 0.0;
  std::thread other([&] {
    for (int r = 0; r < rounds; ++r) {
      while (turn.load() != 2 * r + 1) {}
      for (double& v : buf) v += 1.0;
      turn.store(2 * r + 2);
    }
  });
  for (int r = 0; r < rounds; ++r) {
    turn.store(2 * r + 1);
    while (turn.load() != 2 * r + 2) {}
    const auto a = Clock::now();
    for (double& v : buf) v += 0.5;
    cold += std::chrono::duration<double, std::micro>(Clock::now() - a).count();
  }
  other.join();
  const auto a = Clock::now();
  for (int r = 0; r < rounds; ++r)
    for (double& v : buf) v += 0.5;
  const double hot = std::chrono::duration<double, std::micro>(Clock::now() - a).count();
  return {cold / rounds, hot / rounds};
}

}  // namespace

int main() {
  std::printf("round trip of a cache line between the cores: %.1f ns\n", round_trip_ns(200000));
  std::vector<double> buf(256 * 1024 / sizeof(double), 1.0);
  const auto [cold, hot] = block_us(buf, 2000);
  std::printf("256 KB written by the other core, then updated here: %.1f us per pass (hot here: %.1f us); check %g\n", cold,
              hot, buf[7]);
}
