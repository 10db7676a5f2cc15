// Where the contact kernels find a grain's data: its packed rows, written by
// the fused half kick and drift and read by every contact of the grain.
//
// A grain's three rows (x, y, z, r | vx, vy, vz, m | wx, wy, wz, 1/m) lie side
// by side in one record of kRecord doubles (the last row spare), aligned to a
// cache line: a contact reaches all of a grain's rows in two adjacent lines,
// which the CPU fetches as a pair, instead of three lines in three arrays.
// Its sums (fx, fy, fz, 0 | tx, ty, tz, 0) are one line of kSumRecord doubles.
#pragma once
#include <cstddef>
#include <vector>

namespace sim::detail {

constexpr int kRecord = 16;     // doubles from one grain's rows to the next's
constexpr int kVelocityRow = 4;  // vx, vy, vz, m: offset in the record
constexpr int kSpinRow = 8;      // wx, wy, wz, 1/m
constexpr int kSumRecord = 8;   // doubles from one grain's sums to the next's
constexpr int kTorqueRow = 4;   // tx, ty, tz, 0: offset in the sums

// Doubles in whole cache lines, each line aligned (std::vector of an
// over-aligned type allocates aligned).
struct alignas(64) CacheLine {
  double v[8];
};
class LineBuffer {
 public:
  void resize_doubles(std::size_t n) { lines_.resize((n + 7) / 8); }
  double* data() { return lines_.empty() ? nullptr : lines_.front().v; }
  const double* data() const { return lines_.empty() ? nullptr : lines_.front().v; }

 private:
  std::vector<CacheLine> lines_;
};

}  // namespace sim::detail
