// The grain-grain contacts of a block of neighbour-list rows: the touching
// entries found without branches, then the law on those alone (as wide as
// the CPU allows).
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "sim/contact_law.hpp"
#include "sim/dem_system.hpp"
#include "sim/simd4.hpp"
#include "sim/wide_law.hpp"

namespace sim::detail {

#ifdef __AVX2__
// For a 4-bit touching mask: the four flag bytes, and the lanes of its set
// bits packed to the front (the rest padding, overwritten by the next store).
struct TouchingTables {
  std::uint32_t bytes[16];
  alignas(16) std::int32_t lanes[16][4];
  constexpr TouchingTables() : bytes{}, lanes{} {
    for (int m = 0; m < 16; ++m) {
      int n = 0;
      for (int b = 0; b < 4; ++b) {
        if (m & (1 << b)) {
          bytes[m] |= 1u << (8 * b);
          lanes[m][n++] = b;
        }
      }
    }
  }
};
constexpr TouchingTables kTouchingTables;
constexpr const std::uint32_t* kTouchingBytes = kTouchingTables.bytes;
constexpr const std::int32_t (*kPackedLanes)[4] = kTouchingTables.lanes;
#endif

// The touching entries [k, k1) of the list: their flags set, their indices
// packed to the front of ck, and (the corrected law) the springs of the
// others forgotten; returns how many touch. Branch-free.
template <ContactLaw Law, bool Track>
[[gnu::always_inline]] inline int find_touching(const double* __restrict xr, const int* __restrict row,
                                                const int* __restrict nb, int k, int k1, char* __restrict touching,
                                                double* __restrict sx, double* __restrict sy, double* __restrict sz,
                                                double* __restrict nref, int* __restrict ck) {
  int nc = 0;
#ifdef __AVX2__
  // Four entries at a time. Each grain's x, y, z, r is one 32-byte load;
  // a 4x4 transpose turns four pairs into dx, dy, dz and r_i + r_j vectors,
  // and the test is the scalar one, operation for operation (same FMAs), so
  // it decides exactly as the scalar loop below would. The touching entries
  // are packed to the front of ck without a branch (a table of positions).
  for (; k + 4 <= k1; k += 4) {
    V4 v[4], d[4];
    for (int m = 0; m < 4; ++m) {
      const V4 a = _mm256_load_pd(xr + kRecord * row[k + m]);
      const V4 q = _mm256_load_pd(xr + kRecord * nb[k + m]);
      v[m] = _mm256_blend_pd(_mm256_sub_pd(a, q), _mm256_add_pd(a, q), 0x8);  // dx, dy, dz, r_i + r_j
    }
    transpose(v, d);  // d: dx, dy, dz, r_i + r_j of the four pairs
    const V4 d2 = _mm256_fmadd_pd(d[2], d[2], _mm256_fmadd_pd(d[1], d[1], _mm256_mul_pd(d[0], d[0])));
    const V4 in = _mm256_cmp_pd(d2, _mm256_mul_pd(d[3], d[3]), _CMP_LT_OQ);
    const int mask = _mm256_movemask_pd(in);
    std::memcpy(touching + k, &kTouchingBytes[mask], 4);
    if constexpr (Law == ContactLaw::Corrected) {
      _mm256_storeu_pd(sx + k, _mm256_and_pd(_mm256_loadu_pd(sx + k), in));
      _mm256_storeu_pd(sy + k, _mm256_and_pd(_mm256_loadu_pd(sy + k), in));
      _mm256_storeu_pd(sz + k, _mm256_and_pd(_mm256_loadu_pd(sz + k), in));
    }
    if constexpr (Track) {
      if (nref) _mm256_storeu_pd(nref + k, _mm256_and_pd(_mm256_loadu_pd(nref + k), in));
    }
    _mm_storeu_si128(reinterpret_cast<__m128i*>(ck + nc),
                     _mm_add_epi32(_mm_set1_epi32(k), _mm_load_si128(reinterpret_cast<const __m128i*>(kPackedLanes[mask]))));
    nc += __builtin_popcount(static_cast<unsigned>(mask));
  }
#endif
  for (; k < k1; ++k) {
    const int i = row[k], j = nb[k];
    const double* __restrict a = xr + kRecord * i;
    const double* __restrict q = xr + kRecord * j;
    const double dx = a[0] - q[0], dy = a[1] - q[1], dz = a[2] - q[2];
    const double rsum = a[3] + q[3];
    const bool t = dx * dx + dy * dy + dz * dz < rsum * rsum;
    touching[k] = t;
    // LIGGGHTS 3.8 keeps a separated pair's spring until the next rebuild
    // (a quick re-contact resumes it); the corrected law forgets it at once.
    if constexpr (Law == ContactLaw::Corrected) {
      sx[k] = t ? sx[k] : 0.0; sy[k] = t ? sy[k] : 0.0; sz[k] = t ? sz[k] : 0.0;
    }
    if constexpr (Track) {
      if (nref) nref[k] = t ? nref[k] : 0.0;
    }
    ck[nc] = k;
    nc += t;
  }
  return nc;
}

// Brute-force particle-particle contacts of list rows [b, e), accumulated into
// f and t. Per chunk of rows, a branch-free pass marks the touching entries and
// collects them; the contact law then runs on those alone. In a dense bed about
// half of the listed pairs do not touch, and branching on that inside the law
// was the loop's costliest misprediction. Every array is a restrict parameter,
// so no store (the char flags least of all) makes the compiler reload the
// others. Returns the largest overlap / smaller radius.
template <ContactLaw Law, bool Track>
double pair_contacts_block(const double* __restrict xr, const double* __restrict vm, const double* __restrict wq,
                           const double* __restrict x, const double* __restrict y, const double* __restrict z,
                           const double* __restrict vx, const double* __restrict vy, const double* __restrict vz,
                           const double* __restrict wx, const double* __restrict wy, const double* __restrict wz,
                           const double* __restrict rad, const double* __restrict mass, const int* __restrict mat,
                           const int* __restrict offset, const int* __restrict row, const int* __restrict nb,
                           char* __restrict touching,
                           double* __restrict sx, double* __restrict sy, double* __restrict sz,
                           const PairCoefficients* __restrict table, int stride, const PairCoefficients* one_kind,
                           double* __restrict fx,
                           double* __restrict fy, double* __restrict fz, double* __restrict tx, double* __restrict ty,
                           double* __restrict tz, double* __restrict f4, double* __restrict t4,
                           detail::PairScratch& w, int b, int e, double dt, bool update_history,
                           double* __restrict nref, const double* __restrict inv_mass, double& omega2) {
  constexpr int kChunkRows = 64;  // keeps a chunk's grains in L1 between the passes
  double max_ratio = 0.0;
  for (int r0 = b; r0 < e; r0 += kChunkRows) {
    const int r1 = std::min(e, r0 + kChunkRows);
    w.reserve(static_cast<std::size_t>(offset[r1] - offset[r0]) + 8);  // + 8: the packed store's and the wide law's spare lanes
    int* __restrict ck = w.k.data();
    const int k1 = offset[r1];
    const int nc = find_touching<Law, Track>(xr, row, nb, offset[r0], k1, touching, sx, sy, sz, nref, ck);
    // The law on the touching entries: as wide as the CPU allows
    // (wide_law.hpp), else one at a time; the same operations, with the sums
    // in the list's order either way.
    int c = 0;
    if (nc > 0) {
      const WideContacts wc{xr, vm, wq, row, nb, sx, sy, sz, Track ? nref : nullptr, f4, t4, fx, fy, fz, tx, ty, tz,
                            one_kind, table, stride, mat};
      const WideLawMaxima m = wide_law(Law, Track, dt, update_history, wc, ck, nc);
      if (m.ratio >= 0.0) {  // negative: no wide target here
        max_ratio = std::max(max_ratio, m.ratio);
        if constexpr (Track) omega2 = std::max(omega2, m.omega2);
        c = nc;
      }
    }
    for (; c < nc; ++c) {
      const int k = ck[c], i = row[k], j = nb[k];
      using L = ScalarLanes;
      const GrainLanes<L> gi{x[i], y[i], z[i], rad[i], vx[i], vy[i], vz[i], mass[i], wx[i], wy[i], wz[i], inv_mass[i]};
      const GrainLanes<L> gj{x[j], y[j], z[j], rad[j], vx[j], vy[j], vz[j], mass[j], wx[j], wy[j], wz[j], inv_mass[j]};
      const PairGeometry<L> g = pair_geometry(gi, gj);
      max_ratio = std::max(max_ratio, g.ratio);
      const PairCoefficients& pc = one_kind ? *one_kind : table[mat[i] * stride + mat[j]];
      const LawOutput<L> o =
          hertz_law<Law, L>(law_coefficients<Law, L>(pc), g.in, dt, sx[k], sy[k], sz[k], update_history);
      const double nx = g.in.nx, ny = g.in.ny, nz = g.in.nz;
      if constexpr (Track) {
        // 1/m* = 1/m_i + 1/m_j (no division)
        omega2 = std::max(omega2, pc.step_stiffness * o.sqrt_rd * (inv_mass[i] + inv_mass[j]));
        if (nref) nref[k] = o.fx * nx + o.fy * ny + o.fz * nz;
      }
      const double qx = ny * o.tz - nz * o.ty, qy = nz * o.tx - nx * o.tz, qz = nx * o.ty - ny * o.tx;  // n x F_t
      fx[i] += o.fx; fy[i] += o.fy; fz[i] += o.fz;
      fx[j] -= o.fx; fy[j] -= o.fy; fz[j] -= o.fz;
      tx[i] -= g.li * qx; ty[i] -= g.li * qy; tz[i] -= g.li * qz;
      tx[j] -= g.lj * qx; ty[j] -= g.lj * qy; tz[j] -= g.lj * qz;
    }
  }
  return max_ratio;
}

}  // namespace sim::detail
