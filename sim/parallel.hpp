// Static work split shared by the threaded loops: thread `tid` of `nt` owns the
// contiguous range [begin, end) of n items, the same every step, so per-thread
// partial sums are combined in a fixed order (deterministic results).
#pragma once
#include <algorithm>
#include <type_traits>
#include <utility>

#include "sim/thread_team.hpp"

namespace sim {

inline void thread_range(int n, int tid, int nt, int& begin, int& end) {
  begin = static_cast<int>(static_cast<long long>(n) * tid / nt);
  end = static_cast<int>(static_cast<long long>(n) * (tid + 1) / nt);
}

}  // namespace sim

namespace sim {

// Threaded loops on a persistent team (thread_team.hpp); on one thread the
// body is called directly. How the blocks below are cut: equal shares (thread_range) by default, or
// range(tid, team, b, e), for loops that should follow another loop's split
// so that each core finds its grains' data in its own cache.
struct EqualBlocks {};
template <class Range>
void block_of(const Range& range, int n, int tid, int team, int& b, int& e) {
  if constexpr (std::is_same_v<std::decay_t<Range>, EqualBlocks>) thread_range(n, tid, team, b, e);
  else range(tid, team, b, e);
}

// block(b, e) returns two values; this returns the largest first and the
// largest second over the contiguous blocks [b, e) of [0, n) that nt threads
// take (one block on one thread). A maximum does not depend on the order, so
// the result is deterministic.
template <class F, class Range = EqualBlocks>
std::pair<double, double> parallel_blocks_max2(ThreadTeam& team, int n, int nt, F&& block, Range&& range = Range{}) {
  if (nt <= 1) return block(0, n);
  std::pair<double, double> part[64];
  nt = std::min(nt, 64);
  team.run(nt, [&](int tid, int nw) {
    int b, e;
    block_of(range, n, tid, nw, b, e);
    part[tid] = block(b, e);
  });
  double m0 = 0.0, m1 = 0.0;
  for (int t = 0; t < nt; ++t) { m0 = std::max(m0, part[t].first); m1 = std::max(m1, part[t].second); }
  return {m0, m1};
}

// The same for one maximum.
template <class F, class Range = EqualBlocks>
double parallel_blocks_max(ThreadTeam& team, int n, int nt, F&& block, Range&& range = Range{}) {
  return parallel_blocks_max2(
             team, n, nt, [&](int b, int e) { return std::pair<double, double>{block(b, e), 0.0}; },
             std::forward<Range>(range))
      .first;
}

}  // namespace sim
