// Four doubles at a time (AVX2): the lane type and the loads the kernels share.
#pragma once
#ifdef __AVX2__
#include <immintrin.h>

#include "sim/packed_rows.hpp"

namespace sim::detail {

using V4 = __m256d;  // four doubles; + - * / act lane by lane (GCC vector type)
inline V4 v4(double a) { return _mm256_set1_pd(a); }
inline V4 select(V4 mask, V4 a, V4 b) { return _mm256_blendv_pd(b, a, mask); }
inline V4 greater(V4 a, V4 b) { return _mm256_cmp_pd(a, b, _CMP_GT_OQ); }
// Rows r[0..3] (one grain's four fields each) to columns c[0..3] (one field of four grains).
[[gnu::always_inline]] inline void transpose(const V4 r[4], V4 c[4]) {
  const V4 t0 = _mm256_unpacklo_pd(r[0], r[1]), t1 = _mm256_unpackhi_pd(r[0], r[1]);
  const V4 t2 = _mm256_unpacklo_pd(r[2], r[3]), t3 = _mm256_unpackhi_pd(r[2], r[3]);
  c[0] = _mm256_permute2f128_pd(t0, t2, 0x20); c[1] = _mm256_permute2f128_pd(t1, t3, 0x20);
  c[2] = _mm256_permute2f128_pd(t0, t2, 0x31); c[3] = _mm256_permute2f128_pd(t1, t3, 0x31);
}
// Rows of the grains idx[0..3] from the packed records (packed_rows.hpp).
[[gnu::always_inline]] inline void load_columns(const double* packed, const int idx[4], V4 c[4]) {
  V4 r[4];
  for (int l = 0; l < 4; ++l) r[l] = _mm256_load_pd(packed + kRecord * idx[l]);
  transpose(r, c);
}

#endif

}  // namespace sim::detail
