// Static work split shared by the threaded loops: thread `tid` of `nt` owns the
// contiguous range [begin, end) of n items, the same every step, so per-thread
// partial sums are combined in a fixed order (deterministic results).
#pragma once

namespace sim {

inline void thread_range(int n, int tid, int nt, int& begin, int& end) {
  begin = static_cast<int>(static_cast<long long>(n) * tid / nt);
  end = static_cast<int>(static_cast<long long>(n) * (tid + 1) / nt);
}

}  // namespace sim
