// The grain-grain contacts of a block of neighbour-list rows: the touching
// entries found without branches, then the law on those alone (four at a
// time with AVX2).
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "sim/contact_law.hpp"
#include "sim/contact_law_x4.hpp"
#include "sim/dem_system.hpp"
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
#ifndef __AVX2__
  (void)vm; (void)wq;  // the four-wide loops' packed rows
#endif
  double max_ratio = 0.0;
  for (int r0 = b; r0 < e; r0 += kChunkRows) {
    const int r1 = std::min(e, r0 + kChunkRows);
    w.reserve(static_cast<std::size_t>(offset[r1] - offset[r0]) + 8);  // + 8: the packed store's and the wide law's spare lanes
    int* __restrict ck = w.k.data();
    const int k1 = offset[r1];
    int k = offset[r0], nc = 0;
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
    int c = 0;
#ifdef __AVX2__
    if (w.use_wide && nc > 0) {
      // The law as wide as the CPU allows (wide_law.hpp), with the sums in
      // the same order as below: the same results to rounding.
      const WideContacts wc{xr, vm, wq, row, nb, sx, sy, sz, Track ? nref : nullptr, f4, t4, fx, fy, fz, tx, ty, tz,
                            one_kind, table, stride, mat};
      const WideLawMaxima m = wide_law(Law, Track, dt, update_history, wc, ck, nc);
      if (m.ratio >= 0.0) {  // negative: no wide target here
        max_ratio = std::max(max_ratio, m.ratio);
        if constexpr (Track) omega2 = std::max(omega2, m.omega2);
        c = nc;
      }
    }
    // Four contacts at a time; the spare lanes of a last group of fewer
    // repeat the chunk's last contact (so ck needs no lane test), and only the
    // real ones are added.
    if (nc > c)
      for (int l = 0; l < 3; ++l) ck[nc + l] = ck[nc - 1];
    for (; c < nc; c += 4) {
      const int lanes = std::min(4, nc - c);
      int kk[4], ii[4], jj[4];
      const PairCoefficients* pcs[4];
      for (int l = 0; l < 4; ++l) {
        kk[l] = ck[c + l];
        ii[l] = row[kk[l]];
        jj[l] = nb[kk[l]];
        pcs[l] = one_kind ? one_kind : &table[mat[ii[l]] * stride + mat[jj[l]]];
      }
      const FourContacts o = hertz_history_x4<Law, Track>(
          xr, vm, wq, ii, jj, _mm256_set_pd(sx[kk[3]], sx[kk[2]], sx[kk[1]], sx[kk[0]]),
          _mm256_set_pd(sy[kk[3]], sy[kk[2]], sy[kk[1]], sy[kk[0]]),
          _mm256_set_pd(sz[kk[3]], sz[kk[2]], sz[kk[1]], sz[kk[0]]), pcs, one_kind, dt, update_history);
      max_ratio = std::max(max_ratio, std::max(std::max(o.ratio[0], o.ratio[1]), std::max(o.ratio[2], o.ratio[3])));
      if constexpr (Track) {
        // Spare lanes repeat a real contact, so they change no maximum.
        omega2 = std::max(omega2, std::max(std::max(o.omega2[0], o.omega2[1]), std::max(o.omega2[2], o.omega2[3])));
        if (nref)
          for (int l = 0; l < lanes; ++l) nref[kk[l]] = o.fn_ref[l];
      }
      if (f4) {
        // Into the packed sums: a lane's force and n x F_t as rows (x, y, z,
        // 0), one add per grain; the products and sums of the scalar
        // updates below, component by component.
        const V4 zero = _mm256_setzero_pd();
        const V4 fc[4] = {o.fx, o.fy, o.fz, zero}, qc[4] = {o.qx, o.qy, o.qz, zero};
        V4 fr[4], qr[4];
        transpose(fc, fr);
        transpose(qc, qr);
        for (int l = 0; l < lanes; ++l) {
          const int k = kk[l];
          double *fi = f4 + kSumRecord * ii[l], *fj = f4 + kSumRecord * jj[l], *ti = t4 + kSumRecord * ii[l], *tj = t4 + kSumRecord * jj[l];
          sx[k] = o.sx[l]; sy[k] = o.sy[l]; sz[k] = o.sz[l];
          _mm256_storeu_pd(fi, _mm256_add_pd(_mm256_loadu_pd(fi), fr[l]));
          _mm256_storeu_pd(fj, _mm256_sub_pd(_mm256_loadu_pd(fj), fr[l]));
          _mm256_storeu_pd(ti, _mm256_fnmadd_pd(_mm256_set1_pd(o.li[l]), qr[l], _mm256_loadu_pd(ti)));
          _mm256_storeu_pd(tj, _mm256_fnmadd_pd(_mm256_set1_pd(o.lj[l]), qr[l], _mm256_loadu_pd(tj)));
        }
        continue;
      }
      for (int l = 0; l < lanes; ++l) {
        const int k = kk[l], i = ii[l], j = jj[l];
        sx[k] = o.sx[l]; sy[k] = o.sy[l]; sz[k] = o.sz[l];
        fx[i] += o.fx[l]; fy[i] += o.fy[l]; fz[i] += o.fz[l];
        fx[j] -= o.fx[l]; fy[j] -= o.fy[l]; fz[j] -= o.fz[l];
        const double li = o.li[l], lj = o.lj[l];
        tx[i] -= li * o.qx[l]; ty[i] -= li * o.qy[l]; tz[i] -= li * o.qz[l];
        tx[j] -= lj * o.qx[l]; ty[j] -= lj * o.qy[l]; tz[j] -= lj * o.qz[l];
      }
    }
#endif
    for (; c < nc; ++c) {
      const int k = ck[c], i = row[k], j = nb[k];
      const double ri = rad[i], rj = rad[j];
      const double dx = x[i] - x[j], dy = y[i] - y[j], dz = z[i] - z[j];
      const double rsum = ri + rj;
      const double r = std::sqrt(dx * dx + dy * dy + dz * dz);
      const double overlap = rsum - r;
      max_ratio = std::max(max_ratio, overlap / std::min(ri, rj));
      ContactState s;
      s.normal = Vec3{dx, dy, dz} * (1.0 / r);
      s.overlap = overlap;
      s.v_rel = Vec3{vx[i] - vx[j], vy[i] - vy[j], vz[i] - vz[j]};
      const double li = ri - 0.5 * overlap, lj = rj - 0.5 * overlap;
      s.w_lever = Vec3{li * wx[i] + lj * wx[j], li * wy[i] + lj * wy[j], li * wz[i] + lj * wz[j]};
      // R* and m* from one division.
      const double mi = mass[i], mj = mass[j], msum = mi + mj;
      const double inv = 1.0 / (rsum * msum);
      s.r_eff = ri * rj * msum * inv;
      s.m_eff = mi * mj * rsum * inv;
      Vec3 shear{sx[k], sy[k], sz[k]};
      const PairCoefficients& pc = one_kind ? *one_kind : table[mat[i] * stride + mat[j]];
      const ContactForce cf = hertz_history<Law>(pc, s, dt, shear, update_history);
      sx[k] = shear.x; sy[k] = shear.y; sz[k] = shear.z;
      if constexpr (Track) {
        omega2 = std::max(omega2, pc.step_stiffness *
                                      std::sqrt(s.r_eff * overlap) * (inv_mass[i] + inv_mass[j]));
        if (nref) nref[k] = dot(cf.force, s.normal);
      }
      const Vec3 tq = cross(s.normal, cf.tangential);
      fx[i] += cf.force.x; fy[i] += cf.force.y; fz[i] += cf.force.z;
      fx[j] -= cf.force.x; fy[j] -= cf.force.y; fz[j] -= cf.force.z;
      tx[i] -= li * tq.x; ty[i] -= li * tq.y; tz[i] -= li * tq.z;
      tx[j] -= lj * tq.x; ty[j] -= lj * tq.y; tz[j] -= lj * tq.z;
    }
  }
  return max_ratio;
}

}  // namespace sim::detail
