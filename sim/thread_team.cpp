#include "sim/thread_team.hpp"

#include <atomic>
#include <chrono>
#include <cstdint>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>
#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

namespace sim {

namespace {

inline void cpu_pause() {
#if defined(__x86_64__) || defined(__i386__)
  _mm_pause();
#endif
}

using Clock = std::chrono::steady_clock;

// How long an idle worker spins before it blocks: longer than the serial
// work between two passes of a step (a few microseconds), far shorter than
// anything a user would see as a busy idle core.
constexpr auto kSpinBeforeBlocking = std::chrono::microseconds(300);
// How long a waiting thread spins before it yields its core at every turn
// (a worker descheduled behind another job: the waiter lets it run).
constexpr auto kSpinBeforeYielding = std::chrono::microseconds(1000);

}  // namespace

struct ThreadTeam::Impl {
  std::vector<std::thread> workers;  // worker w is workers[w - 1]
  // A run's number (high 32 bits) and its thread count (low 32 bits), read
  // together: a worker not in a run never reads another run's count.
  std::atomic<std::uint64_t> generation{0};
  std::atomic<int> remaining{0};
  std::atomic<bool> stop{false};
  void* body = nullptr;  // the current run's body, called as call(body, w, nw)
  void (*call)(void*, int, int) = nullptr;
  std::atomic<int> barrier_count{0};
  std::atomic<std::uint32_t> barrier_phase{0};
  std::mutex error_mutex;
  std::exception_ptr error;

  ~Impl() {
    stop.store(true, std::memory_order_release);
    generation.fetch_add(std::uint64_t{1} << 32, std::memory_order_release);
    generation.notify_all();
    for (std::thread& t : workers) t.join();
  }

  void note_error() {
    std::lock_guard<std::mutex> lock(error_mutex);
    if (!error) error = std::current_exception();
  }

  // Worker w, started when the generation was `seen` (runs before its start
  // are not its own).
  void worker_loop(int w, std::uint64_t seen) {
    for (;;) {
      std::uint64_t g = generation.load(std::memory_order_acquire);
      const Clock::time_point start = Clock::now();
      for (int spins = 0; g == seen; g = generation.load(std::memory_order_acquire)) {
        cpu_pause();
        if (++spins % 256 == 0 && Clock::now() - start > kSpinBeforeBlocking) {
          generation.wait(seen, std::memory_order_acquire);
          spins = 0;
        }
      }
      seen = g;
      if (stop.load(std::memory_order_acquire)) return;
      const int run_nw = static_cast<int>(g & 0xffffffffu);
      if (w < run_nw) {
        try {
          call(body, w, run_nw);
        } catch (...) {
          note_error();
        }
        remaining.fetch_sub(1, std::memory_order_release);
      }
    }
  }

  // Spins (and, after a while, yields) until done() holds.
  template <class Done>
  static void wait_until(Done&& done) {
    const Clock::time_point start = Clock::now();
    bool yielding = false;
    for (int spins = 0; !done(); ++spins) {
      if (yielding) {
        std::this_thread::yield();
      } else {
        cpu_pause();
        if (spins % 256 == 255 && Clock::now() - start > kSpinBeforeYielding) yielding = true;
      }
    }
  }
};

ThreadTeam::ThreadTeam() : impl_(std::make_unique<Impl>()) {}
ThreadTeam::~ThreadTeam() = default;
ThreadTeam::ThreadTeam(const ThreadTeam&) : impl_(std::make_unique<Impl>()) {}
ThreadTeam& ThreadTeam::operator=(const ThreadTeam&) { return *this; }
ThreadTeam::ThreadTeam(ThreadTeam&&) noexcept = default;
ThreadTeam& ThreadTeam::operator=(ThreadTeam&&) noexcept = default;

void ThreadTeam::run_on_workers(int nw, void* body, void (*call)(void*, int, int)) {
  if (!impl_) impl_ = std::make_unique<Impl>();
  Impl& t = *impl_;
  while (static_cast<int>(t.workers.size()) < nw - 1) {
    const int w = static_cast<int>(t.workers.size()) + 1;
    const std::uint64_t now = t.generation.load(std::memory_order_relaxed);
    t.workers.emplace_back([&t, w, now] { t.worker_loop(w, now); });
  }
  t.body = body;
  t.call = call;
  t.error = nullptr;
  t.remaining.store(nw - 1, std::memory_order_relaxed);
  const std::uint64_t g = t.generation.load(std::memory_order_relaxed);
  // Publishes the body, and nw_ for barrier().
  t.generation.store(((g >> 32) + 1) << 32 | static_cast<std::uint32_t>(nw), std::memory_order_release);
  t.generation.notify_all();  // a system call only when a worker has blocked
  try {
    call(body, 0, nw);
  } catch (...) {
    t.note_error();
  }
  Impl::wait_until([&] { return t.remaining.load(std::memory_order_acquire) == 0; });
  if (t.error) std::rethrow_exception(t.error);
}

void ThreadTeam::barrier() {
  if (nw_ <= 1) return;
  Impl& t = *impl_;
  const std::uint32_t phase = t.barrier_phase.load(std::memory_order_acquire);
  if (t.barrier_count.fetch_add(1, std::memory_order_acq_rel) + 1 == nw_) {
    t.barrier_count.store(0, std::memory_order_relaxed);
    t.barrier_phase.store(phase + 1, std::memory_order_release);
  } else {
    Impl::wait_until([&] { return t.barrier_phase.load(std::memory_order_acquire) != phase; });
  }
}

}  // namespace sim
