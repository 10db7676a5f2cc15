// Static work split shared by the threaded loops: thread `tid` of `nt` owns the
// contiguous range [begin, end) of n items, the same every step, so per-thread
// partial sums are combined in a fixed order (deterministic results).
#pragma once
#include <algorithm>
#include <omp.h>
#include <type_traits>
#include <utility>

namespace sim {

inline void thread_range(int n, int tid, int nt, int& begin, int& end) {
  begin = static_cast<int>(static_cast<long long>(n) * tid / nt);
  end = static_cast<int>(static_cast<long long>(n) * (tid + 1) / nt);
}

}  // namespace sim

namespace sim {

// Threaded loops that make no OpenMP runtime call at all for one thread: a
// team of one still pays for its barriers (futex calls), which dominated small
// scenes. body(i) for i in [0, n), statically split.
template <class F>
void parallel_for(int n, int nt, F&& body) {
  if (nt <= 1) {
    for (int i = 0; i < n; ++i) body(i);
    return;
  }
#pragma omp parallel for num_threads(nt) schedule(static)
  for (int i = 0; i < n; ++i) body(i);
}

// How the blocks below are cut: equal shares (thread_range) by default, or
// range(tid, team, b, e), for loops that should follow another loop's split
// so that each core finds its grains' data in its own cache.
struct EqualBlocks {};
template <class Range>
void block_of(const Range& range, int n, int tid, int team, int& b, int& e) {
  if constexpr (std::is_same_v<std::decay_t<Range>, EqualBlocks>) thread_range(n, tid, team, b, e);
  else range(tid, team, b, e);
}

// The largest of block(b, e) over the contiguous blocks [b, e) of [0, n) that
// a team of nt threads takes (one block on one thread); the maximum does not
// depend on the order, so the result is deterministic.
template <class F, class Range = EqualBlocks>
double parallel_blocks_max(int n, int nt, F&& block, Range&& range = Range{}) {
  if (nt <= 1) return block(0, n);
  double m = 0.0;
#pragma omp parallel num_threads(nt) reduction(max : m)
  {
    int b, e;
    block_of(range, n, omp_get_thread_num(), omp_get_num_threads(), b, e);
    m = std::max(m, block(b, e));
  }
  return m;
}

// The same for two maxima found in one pass (block returns both).
template <class F, class Range = EqualBlocks>
std::pair<double, double> parallel_blocks_max2(int n, int nt, F&& block, Range&& range = Range{}) {
  if (nt <= 1) return block(0, n);
  double m0 = 0.0, m1 = 0.0;
#pragma omp parallel num_threads(nt) reduction(max : m0, m1)
  {
    int b, e;
    block_of(range, n, omp_get_thread_num(), omp_get_num_threads(), b, e);
    const std::pair<double, double> r = block(b, e);
    m0 = std::max(m0, r.first);
    m1 = std::max(m1, r.second);
  }
  return {m0, m1};
}

// body() run by each thread of a team of nt (once, serially, for one thread;
// orphaned `omp single`/`omp barrier` inside it are then no-ops).
template <class F>
void parallel_region(int nt, F&& body) {
  if (nt <= 1) {
    body();
    return;
  }
#pragma omp parallel num_threads(nt)
  body();
}

}  // namespace sim
