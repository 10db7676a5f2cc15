#include "sim/dem_system.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#ifdef __AVX2__
#include <immintrin.h>
#endif
#include <omp.h>
#include <sstream>
#include <type_traits>

#include "sim/parallel.hpp"
#include "sim/timestep.hpp"

namespace sim {

namespace {

struct KickDriftArrays {
  double *x, *y, *z, *vx, *vy, *vz, *wx, *wy, *wz;
  const double *fx, *fy, *fz, *tx, *ty, *tz, *im, *ii, *x0, *y0, *z0;
};

// The largest squared displacement of grains [b, e) since the list build
// (1e300 on a NaN, which forces a rebuild that reports it).
[[gnu::always_inline]] inline double largest_displacement(const double* __restrict x, const double* __restrict y,
                                                          const double* __restrict z, const double* __restrict x0,
                                                          const double* __restrict y0, const double* __restrict z0,
                                                          int b, int e) {
  double mv = 0.0;
  int bad = 0;
#pragma omp simd reduction(max : mv) reduction(| : bad)
  for (int i = b; i < e; ++i) {
    const double dx = x[i] - x0[i], dy = y[i] - y0[i], dz = z[i] - z0[i];
    const double d2 = dx * dx + dy * dy + dz * dz;
    mv = mv > d2 ? mv : d2;
    bad |= d2 != d2;
  }
  return bad ? 1e300 : mv;
}

// Half kick and drift of grains [b, e); returns the largest squared
// displacement since the list build (1e300 on a NaN, which forces a rebuild
// that reports it), or 0 without a reference.
double kick_drift_block(double* __restrict x, double* __restrict y, double* __restrict z, double* __restrict vx,
                        double* __restrict vy, double* __restrict vz, double* __restrict wx, double* __restrict wy,
                        double* __restrict wz, const double* __restrict fx, const double* __restrict fy,
                        const double* __restrict fz, const double* __restrict tx, const double* __restrict ty,
                        const double* __restrict tz, const double* __restrict im, const double* __restrict ii,
                        const double* __restrict x0, const double* __restrict y0, const double* __restrict z0, int b,
                        int e, double dt, bool have_reference) {
  const double half = 0.5 * dt;
#pragma omp simd
  for (int i = b; i < e; ++i) {
    const double hm = half * im[i], hi = half * ii[i];
    vx[i] += hm * fx[i]; vy[i] += hm * fy[i]; vz[i] += hm * fz[i];
    x[i] += dt * vx[i]; y[i] += dt * vy[i]; z[i] += dt * vz[i];
    wx[i] += hi * tx[i]; wy[i] += hi * ty[i]; wz[i] += hi * tz[i];
  }
  if (!have_reference) return 0.0;
  return largest_displacement(x, y, z, x0, y0, z0, b, e);
}

double kick_drift(const KickDriftArrays& a, int b, int e, double dt, bool have_reference) {
  return kick_drift_block(a.x, a.y, a.z, a.vx, a.vy, a.vz, a.wx, a.wy, a.wz, a.fx, a.fy, a.fz, a.tx, a.ty, a.tz, a.im,
                          a.ii, a.x0, a.y0, a.z0, b, e, dt, have_reference);
}

// Second half kick of grains [b, e) (brute force).
void kick_block(double* __restrict vx, double* __restrict vy, double* __restrict vz, double* __restrict wx,
                double* __restrict wy, double* __restrict wz, const double* __restrict fx, const double* __restrict fy,
                const double* __restrict fz, const double* __restrict tx, const double* __restrict ty,
                const double* __restrict tz, const double* __restrict im, const double* __restrict ii, int b, int e,
                double half) {
#pragma omp simd
  for (int i = b; i < e; ++i) {
    const double hm = half * im[i], hi = half * ii[i];
    vx[i] += hm * fx[i]; vy[i] += hm * fy[i]; vz[i] += hm * fz[i];
    wx[i] += hi * tx[i]; wy[i] += hi * ty[i]; wz[i] += hi * tz[i];
  }
}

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
[[gnu::always_inline]] inline void load_columns(const double* packed, const int idx[4], V4 c[4]) {
  V4 r[4];
  for (int l = 0; l < 4; ++l) r[l] = _mm256_loadu_pd(packed + 4 * idx[l]);
  transpose(r, c);
}

// The results of the contact law for four contacts, lane by lane.
struct FourContacts {
  V4 fx, fy, fz;  // force on i
  V4 qx, qy, qz;  // n x F_t (torques: -l_i q on i, -l_j q on j)
  V4 li, lj;      // lever arms
  V4 sx, sy, sz;  // the spring after this step
  V4 ratio;       // overlap / smaller radius
  V4 fn_ref;      // F . n (the sleeping shortcut's reference load), when tracked
  V4 omega2;      // contact stiffness / m* (the adaptive step's bound), when tracked
};

// The geometry and kinematics of four contacts, lane by lane (what
// ContactState holds for one).
struct FourStates {
  V4 nx, ny, nz, overlap;
  V4 vrx, vry, vrz;  // v_i - v_j
  V4 lx, ly, lz;     // c_i w_i + c_j w_j
  V4 r_eff, m_eff;
};

// The law of hertz_history() for four contacts whose states are given (both
// outcomes of each branch computed, the right one selected per lane, with the
// scalar law's operations in the same order):
// writes the force, n x F_t and the springs (in and out) of `out`, and
// returns sqrt(R* delta) and each lane's step stiffness.
template <ContactLaw Law>
[[gnu::always_inline]] inline void hertz_law_x4(const FourStates& st, const PairCoefficients* const pcs[4],
                                                const PairCoefficients* one_kind, double dt, bool update_history,
                                                FourContacts& out, V4& sqrt_rd_out, V4& stiffness_out) {
  const V4 nx = st.nx, ny = st.ny, nz = st.nz, overlap = st.overlap;
  const V4 vrx = st.vrx, vry = st.vry, vrz = st.vrz, lx = st.lx, ly = st.ly, lz = st.lz;
  const V4 r_eff = st.r_eff, m_eff = st.m_eff;
  V4 sx = out.sx, sy = out.sy, sz = out.sz;
  V4 youngs, shear_mod, friction, beta, s2e, s8g, stiffness;
  if (one_kind || (pcs[0] == pcs[1] && pcs[0] == pcs[2] && pcs[0] == pcs[3])) {  // one pair kind (the usual bed)
    const PairCoefficients& pc = one_kind ? *one_kind : *pcs[0];
    youngs = v4(pc.effective_youngs); shear_mod = v4(pc.effective_shear); friction = v4(pc.friction);
    beta = v4(Law == ContactLaw::Liggghts ? pc.beta : pc.beta_clipped);
    s2e = v4(pc.sqrt_two_youngs); s8g = v4(pc.sqrt_eight_shear); stiffness = v4(pc.step_stiffness);
  } else {
    auto lanes = [&](auto field) {
      return _mm256_set_pd(field(*pcs[3]), field(*pcs[2]), field(*pcs[1]), field(*pcs[0]));
    };
    youngs = lanes([](const PairCoefficients& p) { return p.effective_youngs; });
    shear_mod = lanes([](const PairCoefficients& p) { return p.effective_shear; });
    friction = lanes([](const PairCoefficients& p) { return p.friction; });
    beta = lanes([](const PairCoefficients& p) { return Law == ContactLaw::Liggghts ? p.beta : p.beta_clipped; });
    s2e = lanes([](const PairCoefficients& p) { return p.sqrt_two_youngs; });
    s8g = lanes([](const PairCoefficients& p) { return p.sqrt_eight_shear; });
    stiffness = lanes([](const PairCoefficients& p) { return p.step_stiffness; });
  }
  const V4 sqrt_rd = _mm256_sqrt_pd(r_eff * overlap);
  const V4 kn = v4(4.0 / 3.0) * youngs * sqrt_rd;
  const V4 kt = v4(8.0) * shear_mod * sqrt_rd;
  const V4 root = v4(-2.0 * kSqrtFiveSixths) * beta * _mm256_sqrt_pd(sqrt_rd * m_eff);
  const V4 gamma_n = root * s2e;
  const V4 gamma_t = root * s8g;
  const V4 vn = vrx * nx + vry * ny + vrz * nz;
  V4 fn = kn * overlap - gamma_n * vn;
  if constexpr (Law == ContactLaw::Corrected) fn = select(_mm256_cmp_pd(fn, v4(0.0), _CMP_LT_OQ), v4(0.0), fn);
  const V4 vtx = vrx - vn * nx, vty = vry - vn * ny, vtz = vrz - vn * nz;
  const V4 vtrx = vtx + (ny * lz - nz * ly), vtry = vty + (nz * lx - nx * lz), vtrz = vtz + (nx * ly - ny * lx);
  if (update_history) {
    if constexpr (Law == ContactLaw::Liggghts) {
      sx = sx + vtrx * v4(dt); sy = sy + vtry * v4(dt); sz = sz + vtrz * v4(dt);
      const V4 rsht = sx * nx + sy * ny + sz * nz;
      sx = sx - rsht * nx; sy = sy - rsht * ny; sz = sz - rsht * nz;
    } else {
      const V4 mag2 = sx * sx + sy * sy + sz * sz;
      const V4 rsht = sx * nx + sy * ny + sz * nz;
      sx = sx - rsht * nx; sy = sy - rsht * ny; sz = sz - rsht * nz;
      const V4 proj2 = sx * sx + sy * sy + sz * sz;
      const V4 some = greater(proj2, v4(0.0));
      const V4 keep = _mm256_sqrt_pd(mag2 / select(some, proj2, v4(1.0)));
      sx = select(some, sx * keep, sx); sy = select(some, sy * keep, sy); sz = select(some, sz * keep, sz);
      sx = sx + vtrx * v4(dt); sy = sy + vtry * v4(dt); sz = sz + vtrz * v4(dt);
    }
  }
  V4 ftx = sx * -kt, fty = sy * -kt, ftz = sz * -kt;
  const V4 spring2 = kt * kt * (sx * sx + sy * sy + sz * sz);
  const V4 cap = Law == ContactLaw::Liggghts ? friction * _mm256_andnot_pd(v4(-0.0), fn) : friction * fn;
  const V4 slip = greater(spring2, cap * cap);
  // Slip: the spring cut back to the cap, no damping (and the history with it).
  const V4 cut = cap / _mm256_sqrt_pd(select(slip, spring2, v4(1.0)));
  const V4 cx = ftx * cut, cy = fty * cut, cz = ftz * cut;
  ftx = select(slip, cx, ftx - gamma_t * vtrx);
  fty = select(slip, cy, fty - gamma_t * vtry);
  ftz = select(slip, cz, ftz - gamma_t * vtrz);
  if (update_history) {
    const V4 back = v4(-1.0) / kt;
    sx = select(slip, ftx * back, sx); sy = select(slip, fty * back, sy); sz = select(slip, ftz * back, sz);
  }
  if constexpr (Law == ContactLaw::Corrected) {
    // Sticking: spring + damping capped as well.
    const V4 ft2 = ftx * ftx + fty * fty + ftz * ftz;
    const V4 over = _mm256_andnot_pd(slip, greater(ft2, cap * cap));
    const V4 scale = cap / _mm256_sqrt_pd(select(over, ft2, v4(1.0)));
    ftx = select(over, ftx * scale, ftx); fty = select(over, fty * scale, fty); ftz = select(over, ftz * scale, ftz);
  }
  out.fx = fn * nx + ftx; out.fy = fn * ny + fty; out.fz = fn * nz + ftz;
  out.qx = ny * ftz - nz * fty; out.qy = nz * ftx - nx * ftz; out.qz = nx * fty - ny * ftx;
  out.sx = sx; out.sy = sy; out.sz = sz;
  sqrt_rd_out = sqrt_rd;
  stiffness_out = stiffness;
}

// hertz_history() for four touching contacts at once, branch-free (both
// outcomes computed, the right one selected per lane); the operations are
// those of the scalar law, in the same order. Inputs: x, y, z, r and
// vx, vy, vz, m and wx, wy, wz, 1/m of both grains as packed rows, the
// springs, and the pair coefficients per lane. Track: also the reference load
// and stiffness the sleeping and adaptive-step shortcuts keep.
template <ContactLaw Law, bool Track>
[[gnu::always_inline]] inline FourContacts hertz_history_x4(const double* xr, const double* vm, const double* wq, const int ii[4],
                                     const int jj[4], V4 sx, V4 sy, V4 sz, const PairCoefficients* const pcs[4],
                                     const PairCoefficients* one_kind, double dt, bool update_history) {
  V4 a[4], b[4], va[4], vb[4], wa[4], wb[4];
  load_columns(xr, ii, a); load_columns(xr, jj, b);
  load_columns(vm, ii, va); load_columns(vm, jj, vb);
  load_columns(wq, ii, wa); load_columns(wq, jj, wb);
  const V4 ri = a[3], rj = b[3];
  const V4 dx = a[0] - b[0], dy = a[1] - b[1], dz = a[2] - b[2];
  const V4 rsum = ri + rj;
  const V4 r = _mm256_sqrt_pd(dx * dx + dy * dy + dz * dz);
  const V4 overlap = rsum - r;
  FourContacts out;
  out.ratio = overlap / _mm256_min_pd(ri, rj);
  const V4 ir = v4(1.0) / r;
  const V4 nx = dx * ir, ny = dy * ir, nz = dz * ir;
  const V4 vrx = va[0] - vb[0], vry = va[1] - vb[1], vrz = va[2] - vb[2];
  const V4 li = ri - v4(0.5) * overlap, lj = rj - v4(0.5) * overlap;
  const V4 lx = li * wa[0] + lj * wb[0], ly = li * wa[1] + lj * wb[1], lz = li * wa[2] + lj * wb[2];
  const V4 mi = va[3], mj = vb[3], msum = mi + mj;
  const V4 inv = v4(1.0) / (rsum * msum);
  const V4 r_eff = ri * rj * msum * inv;
  const V4 m_eff = mi * mj * rsum * inv;
  FourStates st{nx, ny, nz, overlap, vrx, vry, vrz, lx, ly, lz, r_eff, m_eff};
  out.sx = sx; out.sy = sy; out.sz = sz;
  V4 sqrt_rd, stiffness;
  hertz_law_x4<Law>(st, pcs, one_kind, dt, update_history, out, sqrt_rd, stiffness);
  out.li = li; out.lj = lj;
  if constexpr (Track) {
    out.fn_ref = out.fx * nx + out.fy * ny + out.fz * nz;
    // 1/m* = 1/m_i + 1/m_j (the w rows carry 1/m in their fourth lane)
    out.omega2 = stiffness * sqrt_rd * (wa[3] + wb[3]);
  }
  return out;
}
#endif

// Four arrays a, b, c, d into rows a_i, b_i, c_i, d_i.
void pack_rows(const double* __restrict a, const double* __restrict b, const double* __restrict c,
               const double* __restrict d, double* __restrict out, int n) {
  int i = 0;
#ifdef __AVX2__
  for (; i + 4 <= n; i += 4) {
    const V4 cols[4] = {_mm256_loadu_pd(a + i), _mm256_loadu_pd(b + i), _mm256_loadu_pd(c + i), _mm256_loadu_pd(d + i)};
    V4 rows[4];
    transpose(cols, rows);
    for (int l = 0; l < 4; ++l) _mm256_storeu_pd(out + 4 * (i + l), rows[l]);
  }
#endif
  for (; i < n; ++i) {
    out[4 * i] = a[i]; out[4 * i + 1] = b[i]; out[4 * i + 2] = c[i]; out[4 * i + 3] = d[i];
  }
}

// Rows (a_i, b_i, c_i, pad) of grains [b, e) back into the arrays a, b, c.
void unpack_rows(const double* __restrict rows, double* __restrict a, double* __restrict bb, double* __restrict c,
                 int b, int e) {
  int i = b;
#ifdef __AVX2__
  for (; i + 4 <= e; i += 4) {
    const V4 r[4] = {_mm256_loadu_pd(rows + 4 * i), _mm256_loadu_pd(rows + 4 * (i + 1)),
                     _mm256_loadu_pd(rows + 4 * (i + 2)), _mm256_loadu_pd(rows + 4 * (i + 3))};
    V4 cols[4];
    transpose(r, cols);
    _mm256_storeu_pd(a + i, cols[0]); _mm256_storeu_pd(bb + i, cols[1]); _mm256_storeu_pd(c + i, cols[2]);
  }
#endif
  for (; i < e; ++i) {
    a[i] = rows[4 * i]; bb[i] = rows[4 * i + 1]; c[i] = rows[4 * i + 2];
  }
}

// Grain i's packed sums (see DemSystem::packed_f_) started at its weight m g,
// with zero torque.
inline void start_packed_sums(double* f4, double* t4, std::size_t i, double m, const Vec3& g) {
  const double weight[4] = {m * g.x, m * g.y, m * g.z, 0.0};
  std::memcpy(f4 + 4 * i, weight, sizeof weight);
  for (int c = 0; c < 4; ++c) t4[4 * i + c] = 0.0;
}

// Where the fused half kick and drift puts what the contact pass reads next.
struct DriftOutputs {
  const double *radius, *mass;
  double *xr, *vm, *w;           // packed rows (see pack_rows)
  double *f4, *t4;               // the packed sums: started at the weight, zero torque
  Vec3 gravity;
};

#ifdef __AVX2__

// Writes grains i..i+3's packed rows (x, y, z, r; vx, vy, vz, m; wx, wy, wz,
// 1/m) from their new values in registers and starts their packed sums
// (o.f4, o.t4) at the weight m g (g4: the gravity vector's components,
// hoisted by the caller) with zero torque. Shared by both kick-drift passes.
[[gnu::always_inline]] inline void pack_four(const DriftOutputs& o, int i, V4 x, V4 y, V4 z, V4 vx, V4 vy, V4 vz,
                                             V4 wx, V4 wy, V4 wz, V4 inv_mass, const V4 (&g4)[3]) {
  const V4 mass = _mm256_loadu_pd(o.mass + i);
  const V4 cols[3][4] = {{x, y, z, _mm256_loadu_pd(o.radius + i)}, {vx, vy, vz, mass}, {wx, wy, wz, inv_mass}};
  double* const out[3] = {o.xr, o.vm, o.w};
  for (int q = 0; q < 3; ++q) {
    V4 rows[4];
    transpose(cols[q], rows);
    for (int l = 0; l < 4; ++l) _mm256_storeu_pd(out[q] + 4 * (i + l), rows[l]);
  }
  const V4 zero = _mm256_setzero_pd();
  const V4 weight[4] = {_mm256_mul_pd(mass, g4[0]), _mm256_mul_pd(mass, g4[1]), _mm256_mul_pd(mass, g4[2]), zero};
  V4 rows[4];
  transpose(weight, rows);
  for (int l = 0; l < 4; ++l) {
    _mm256_storeu_pd(o.f4 + 4 * (i + l), rows[l]);
    _mm256_storeu_pd(o.t4 + 4 * (i + l), zero);
  }
}

// pack_four for one grain.
[[gnu::always_inline]] inline void pack_one(const DriftOutputs& o, int i, double x, double y, double z, double vx,
                                            double vy, double vz, double wx, double wy, double wz, double inv_mass) {
  const double rows[3][4] = {{x, y, z, o.radius[i]}, {vx, vy, vz, o.mass[i]}, {wx, wy, wz, inv_mass}};
  std::memcpy(o.xr + 4 * i, rows[0], sizeof rows[0]);
  std::memcpy(o.vm + 4 * i, rows[1], sizeof rows[1]);
  std::memcpy(o.w + 4 * i, rows[2], sizeof rows[2]);
  start_packed_sums(o.f4, o.t4, static_cast<std::size_t>(i), o.mass[i], o.gravity);
}

// kick_drift() that also writes the four-wide kernel's packed rows and starts
// the packed sums at the weight: the grain is in
// registers here, so the contact pass need not read all of its arrays again.
// The kick and drift are kick_drift_block's operations (one FMA each), so the
// result is bit for bit the same.
double kick_drift_pack(const KickDriftArrays& a, const DriftOutputs& o, int b, int e, double dt, bool have_reference) {
  double *__restrict x = a.x, *__restrict y = a.y, *__restrict z = a.z;
  double *__restrict vx = a.vx, *__restrict vy = a.vy, *__restrict vz = a.vz;
  double *__restrict wx = a.wx, *__restrict wy = a.wy, *__restrict wz = a.wz;
  const double *fx = a.fx, *fy = a.fy, *fz = a.fz, *tx = a.tx, *ty = a.ty, *tz = a.tz;
  const double *__restrict im = a.im, *__restrict ii = a.ii;
  const double half = 0.5 * dt;
  const V4 half4 = v4(half), dt4 = v4(dt);
  const V4 g4[3] = {v4(o.gravity.x), v4(o.gravity.y), v4(o.gravity.z)};
  int i = b;
  for (; i + 4 <= e; i += 4) {
    const V4 hm = _mm256_mul_pd(half4, _mm256_loadu_pd(im + i)), hi = _mm256_mul_pd(half4, _mm256_loadu_pd(ii + i));
    const V4 nvx = _mm256_fmadd_pd(hm, _mm256_loadu_pd(fx + i), _mm256_loadu_pd(vx + i));
    const V4 nvy = _mm256_fmadd_pd(hm, _mm256_loadu_pd(fy + i), _mm256_loadu_pd(vy + i));
    const V4 nvz = _mm256_fmadd_pd(hm, _mm256_loadu_pd(fz + i), _mm256_loadu_pd(vz + i));
    const V4 nx = _mm256_fmadd_pd(dt4, nvx, _mm256_loadu_pd(x + i));
    const V4 ny = _mm256_fmadd_pd(dt4, nvy, _mm256_loadu_pd(y + i));
    const V4 nz = _mm256_fmadd_pd(dt4, nvz, _mm256_loadu_pd(z + i));
    const V4 nwx = _mm256_fmadd_pd(hi, _mm256_loadu_pd(tx + i), _mm256_loadu_pd(wx + i));
    const V4 nwy = _mm256_fmadd_pd(hi, _mm256_loadu_pd(ty + i), _mm256_loadu_pd(wy + i));
    const V4 nwz = _mm256_fmadd_pd(hi, _mm256_loadu_pd(tz + i), _mm256_loadu_pd(wz + i));
    _mm256_storeu_pd(vx + i, nvx); _mm256_storeu_pd(vy + i, nvy); _mm256_storeu_pd(vz + i, nvz);
    _mm256_storeu_pd(x + i, nx); _mm256_storeu_pd(y + i, ny); _mm256_storeu_pd(z + i, nz);
    _mm256_storeu_pd(wx + i, nwx); _mm256_storeu_pd(wy + i, nwy); _mm256_storeu_pd(wz + i, nwz);
    pack_four(o, i, nx, ny, nz, nvx, nvy, nvz, nwx, nwy, nwz, _mm256_loadu_pd(im + i), g4);
  }
  for (; i < e; ++i) {
    const double hm = half * im[i], hi = half * ii[i];
    vx[i] = std::fma(hm, fx[i], vx[i]); vy[i] = std::fma(hm, fy[i], vy[i]); vz[i] = std::fma(hm, fz[i], vz[i]);
    x[i] = std::fma(dt, vx[i], x[i]); y[i] = std::fma(dt, vy[i], y[i]); z[i] = std::fma(dt, vz[i], z[i]);
    wx[i] = std::fma(hi, tx[i], wx[i]); wy[i] = std::fma(hi, ty[i], wy[i]); wz[i] = std::fma(hi, tz[i], wz[i]);
    pack_one(o, i, x[i], y[i], z[i], vx[i], vy[i], vz[i], wx[i], wy[i], wz[i], im[i]);
  }
  if (!have_reference) return 0.0;
  return largest_displacement(x, y, z, a.x0, a.y0, a.z0, b, e);
}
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
    w.reserve(static_cast<std::size_t>(offset[r1] - offset[r0]) + 4);  // + 4: the packed store writes four lanes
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
        const V4 a = _mm256_loadu_pd(xr + 4 * row[k + m]);
        const V4 q = _mm256_loadu_pd(xr + 4 * nb[k + m]);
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
      const double* __restrict a = xr + 4 * i;
      const double* __restrict q = xr + 4 * j;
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
    // Four contacts at a time; the spare lanes of a last group of fewer
    // repeat the chunk's last contact (so ck needs no lane test), and only the
    // real ones are added.
    if (nc > 0)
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
          double *fi = f4 + 4 * ii[l], *fj = f4 + 4 * jj[l], *ti = t4 + 4 * ii[l], *tj = t4 + 4 * jj[l];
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

#ifdef __AVX2__
// The states of grains i..i+3 as 64-bit lanes (for lane masks).
inline __m256i four_states(const char* state) {
  std::int32_t four;
  std::memcpy(&four, state, 4);
  return _mm256_cvtepi8_epi64(_mm_cvtsi32_si128(four));
}
inline V4 lanes_equal(__m256i st, char code) { return _mm256_castsi256_pd(_mm256_cmpeq_epi64(st, _mm256_set1_epi64x(code))); }

struct Kicked { V4 x, y, z; };
// v += h f for four grains (one FMA per component), stored where `take` is
// set; returns the kicked values.
inline Kicked kick_four(V4 h, const double* fx, const double* fy, const double* fz, double* vx, double* vy, double* vz,
                        V4 take) {
  const V4 ox = _mm256_loadu_pd(vx), oy = _mm256_loadu_pd(vy), oz = _mm256_loadu_pd(vz);
  const Kicked n{_mm256_fmadd_pd(h, _mm256_loadu_pd(fx), ox), _mm256_fmadd_pd(h, _mm256_loadu_pd(fy), oy),
                 _mm256_fmadd_pd(h, _mm256_loadu_pd(fz), oz)};
  _mm256_storeu_pd(vx, _mm256_blendv_pd(ox, n.x, take));
  _mm256_storeu_pd(vy, _mm256_blendv_pd(oy, n.y, take));
  _mm256_storeu_pd(vz, _mm256_blendv_pd(oz, n.z, take));
  return n;
}
#endif

constexpr char kAsleepState = static_cast<char>(GrainState::Asleep), kAwakeState = static_cast<char>(GrainState::Awake),
               kWokenState = static_cast<char>(GrainState::Woken), kBallisticState = static_cast<char>(GrainState::Ballistic);

// Half kick and drift of grains [b, e) with grain states (sleeping or
// ballistic on). An awake grain moves and spins; a ballistic grain flies
// (outside the list, so it decides no rebuild); a sleeping grain stays put and
// a grain woken last step starts from rest with the full force of this step
// (its last force missed its frozen pairs). Both of those are at rest (v = w =
// 0), so masking their kick leaves them bit for bit where they were. Returns
// the largest squared displacement of an awake grain since the list build and,
// with x1 (the positions at the last spring forget), of a grain not asleep
// since then (the springs' clock, see DemSystem::forget_separated_springs).
// With o (AVX2), it also writes the four-wide kernel's packed rows and starts
// the packed sums at the weight, as kick_drift_pack does.
std::pair<double, double> kick_drift_states_block(double* __restrict x, double* __restrict y, double* __restrict z, double* __restrict vx,
                               double* __restrict vy, double* __restrict vz, double* __restrict wx,
                               double* __restrict wy, double* __restrict wz, const double* __restrict fx,
                               const double* __restrict fy, const double* __restrict fz, const double* __restrict tx,
                               const double* __restrict ty, const double* __restrict tz, const double* __restrict im,
                               const double* __restrict ii, const double* __restrict x0, const double* __restrict y0,
                               const double* __restrict z0, const double* __restrict x1,
                               const double* __restrict y1, const double* __restrict z1, char* __restrict state, int b,
                               int e, double dt, bool have_reference, const DriftOutputs* o) {
  const double half = 0.5 * dt;
  // Three passes: the kick and drift (four grains at a time, the states read
  // as lane masks), the displacement of the grains that were awake, then
  // woken grains become awake.
  int i = b;
  double mv = 0.0, clock = x1 ? 0.0 : 1e300;  // no forget reference yet: forget now (which sets one)
  int bad = 0;
#ifdef __AVX2__
  // The scalar loop's operations: hm = (half or 0) * 1/m, then one FMA each.
  const V4 half4 = v4(half), dt4 = v4(dt), all = _mm256_castsi256_pd(_mm256_set1_epi64x(-1));
  const Vec3 g = o ? o->gravity : Vec3{};
  const V4 g4[3] = {v4(g.x), v4(g.y), v4(g.z)};
  // The displacements since the build and the forget, in the same pass (the
  // sums of squares contract to the scalar loops' FMAs; a maximum does not
  // depend on the order).
  auto sq3 = [](V4 a, V4 b, V4 c) { return _mm256_fmadd_pd(c, c, _mm256_fmadd_pd(b, b, _mm256_mul_pd(a, a))); };
  V4 mv4 = v4(0.0), bad4 = v4(0.0), clock4 = v4(0.0);
  for (; i + 4 <= e; i += 4) {
    const __m256i st = four_states(state + i);
    const V4 awake = lanes_equal(st, kAwakeState);
    const V4 moves = _mm256_or_pd(awake, lanes_equal(st, kBallisticState));
    // Masked to 0, the kick leaves a grain bit for bit where it was.
    const V4 hm = _mm256_mul_pd(_mm256_and_pd(moves, half4), _mm256_loadu_pd(im + i));
    const V4 hi = _mm256_mul_pd(_mm256_and_pd(awake, half4), _mm256_loadu_pd(ii + i));
    const Kicked v = kick_four(hm, fx + i, fy + i, fz + i, vx + i, vy + i, vz + i, all);
    const V4 nx = _mm256_fmadd_pd(dt4, v.x, _mm256_loadu_pd(x + i));
    const V4 ny = _mm256_fmadd_pd(dt4, v.y, _mm256_loadu_pd(y + i));
    const V4 nz = _mm256_fmadd_pd(dt4, v.z, _mm256_loadu_pd(z + i));
    _mm256_storeu_pd(x + i, nx); _mm256_storeu_pd(y + i, ny); _mm256_storeu_pd(z + i, nz);
    const Kicked w = kick_four(hi, tx + i, ty + i, tz + i, wx + i, wy + i, wz + i, all);
    if (o) pack_four(*o, i, nx, ny, nz, v.x, v.y, v.z, w.x, w.y, w.z, _mm256_loadu_pd(im + i), g4);
    if (have_reference) {
      const V4 d2 = _mm256_and_pd(awake, sq3(_mm256_sub_pd(nx, _mm256_loadu_pd(x0 + i)), _mm256_sub_pd(ny, _mm256_loadu_pd(y0 + i)),
                                             _mm256_sub_pd(nz, _mm256_loadu_pd(z0 + i))));
      mv4 = _mm256_max_pd(mv4, d2);
      bad4 = _mm256_or_pd(bad4, _mm256_cmp_pd(d2, d2, _CMP_UNORD_Q));
    }
    if (x1) {
      const V4 not_asleep = _mm256_andnot_pd(lanes_equal(st, kAsleepState), all);
      const V4 d2 = _mm256_and_pd(not_asleep, sq3(_mm256_sub_pd(nx, _mm256_loadu_pd(x1 + i)), _mm256_sub_pd(ny, _mm256_loadu_pd(y1 + i)),
                                                  _mm256_sub_pd(nz, _mm256_loadu_pd(z1 + i))));
      clock4 = _mm256_max_pd(clock4, d2);
    }
  }
  {
    alignas(32) double m4[4], c4[4];
    _mm256_store_pd(m4, mv4);
    _mm256_store_pd(c4, clock4);
    for (int l = 0; l < 4; ++l) {
      mv = mv > m4[l] ? mv : m4[l];
      if (x1) clock = clock > c4[l] ? clock : c4[l];
    }
    bad = _mm256_movemask_pd(bad4) != 0;
  }
  const int vector_end = i;
#else
  const int vector_end = b;
#endif
  for (; i < e; ++i) {
    const char s = state[i];
    const bool awake = s == kAwakeState;
    const double hm = (awake || s == kBallisticState ? half : 0.0) * im[i], hi = (awake ? half : 0.0) * ii[i];
    vx[i] += hm * fx[i]; vy[i] += hm * fy[i]; vz[i] += hm * fz[i];
    x[i] += dt * vx[i]; y[i] += dt * vy[i]; z[i] += dt * vz[i];
    wx[i] += hi * tx[i]; wy[i] += hi * ty[i]; wz[i] += hi * tz[i];
#ifdef __AVX2__
    if (o) pack_one(*o, i, x[i], y[i], z[i], vx[i], vy[i], vz[i], wx[i], wy[i], wz[i], im[i]);
#endif
  }
  if (have_reference) {
    for (int i = vector_end; i < e; ++i) {
      const double dx = x[i] - x0[i], dy = y[i] - y0[i], dz = z[i] - z0[i];
      const double r2 = dx * dx + dy * dy + dz * dz;
      const double d2 = static_cast<long>(state[i]) == kAwakeState ? r2 : 0.0;
      mv = mv > d2 ? mv : d2;
      bad |= d2 != d2;
    }
  }
  if (x1) {
    for (int i = vector_end; i < e; ++i) {
      const double dx = x[i] - x1[i], dy = y[i] - y1[i], dz = z[i] - z1[i];
      const double d2 = state[i] == kAsleepState ? 0.0 : dx * dx + dy * dy + dz * dz;
      clock = clock > d2 ? clock : d2;
    }
  }
  for (int i = b; i < e; ++i) state[i] = state[i] == kWokenState ? kAwakeState : state[i];
  return {bad ? 1e300 : mv, clock};
}

// Second half kick of grains [b, e) with grain states, the sleep test (how
// long each awake grain has been slow and nearly force-free) and the largest
// squared speed, and the longest quiet time of an awake grain (none above
// the sleep time: no grain falls asleep this step). A sleeping grain keeps its
// velocities; a ballistic one only falls.
// (Not inlined: inlined into step(), its restrict parameters are lost and
// the loop stays scalar.)
[[gnu::noinline]] std::pair<double, double> kick_sleep_test_block(double* __restrict vx, double* __restrict vy, double* __restrict vz,
                             double* __restrict wx, double* __restrict wy, double* __restrict wz,
                             const double* __restrict fx, const double* __restrict fy, const double* __restrict fz,
                             const double* __restrict tx, const double* __restrict ty, const double* __restrict tz,
                             const double* __restrict im, const double* __restrict ii, const double* __restrict mass,
                             const double* __restrict radius, double* __restrict quiet_time,
                             const char* __restrict state, int b, int e, double dt, bool sleeping,
                             double speed2_limit, double acceleration_limit) {
  const double half = 0.5 * dt;
  double v2max = 0.0, qmax = 0.0;
  // A sleeping grain keeps its (zero) velocities by a select, a ballistic one
  // only falls. Four grains at a time, with the scalar loop's operations (the
  // sums of squares contract to the same FMAs, as in the touching test).
  int i = b;
#ifdef __AVX2__
  const V4 half4 = v4(half), dt4 = v4(dt), vlim = v4(speed2_limit), alim = v4(acceleration_limit), zero = v4(0.0);
  V4 vmax4 = zero, qmax4 = zero;
  auto sq3 = [](V4 a, V4 b, V4 c) { return _mm256_fmadd_pd(c, c, _mm256_fmadd_pd(b, b, _mm256_mul_pd(a, a))); };
  const V4 all = _mm256_castsi256_pd(_mm256_set1_epi64x(-1));
  for (; i + 4 <= e; i += 4) {
    const __m256i st = four_states(state + i);
    const V4 asleep = lanes_equal(st, kAsleepState);
    const V4 spins = _mm256_andnot_pd(_mm256_or_pd(asleep, lanes_equal(st, kBallisticState)), all);
    const Kicked v = kick_four(_mm256_mul_pd(half4, _mm256_loadu_pd(im + i)), fx + i, fy + i, fz + i, vx + i, vy + i,
                               vz + i, _mm256_andnot_pd(asleep, all));
    const V4 v2 = _mm256_blendv_pd(sq3(v.x, v.y, v.z), zero, asleep);
    vmax4 = _mm256_max_pd(vmax4, v2);
    const Kicked w = kick_four(_mm256_mul_pd(half4, _mm256_loadu_pd(ii + i)), tx + i, ty + i, tz + i, wx + i, wy + i,
                               wz + i, spins);
    if (sleeping) {
      const V4 r = _mm256_loadu_pd(radius + i);
      const V4 w2 = _mm256_mul_pd(_mm256_mul_pd(sq3(w.x, w.y, w.z), r), r);
      const V4 f2 = sq3(_mm256_loadu_pd(fx + i), _mm256_loadu_pd(fy + i), _mm256_loadu_pd(fz + i));
      const V4 fa = _mm256_mul_pd(alim, _mm256_loadu_pd(mass + i));
      const V4 slow = _mm256_and_pd(_mm256_and_pd(_mm256_cmp_pd(v2, vlim, _CMP_LT_OQ), _mm256_cmp_pd(w2, vlim, _CMP_LT_OQ)),
                                    _mm256_cmp_pd(f2, _mm256_mul_pd(fa, fa), _CMP_LT_OQ));
      const V4 oq = _mm256_loadu_pd(quiet_time + i);
      const V4 q = _mm256_and_pd(slow, _mm256_add_pd(oq, dt4));
      _mm256_storeu_pd(quiet_time + i, _mm256_blendv_pd(oq, q, spins));
      qmax4 = _mm256_max_pd(qmax4, _mm256_and_pd(lanes_equal(st, kAwakeState), q));
    }
  }
  {
    alignas(32) double m4[4], q4[4];
    _mm256_store_pd(m4, vmax4);
    _mm256_store_pd(q4, qmax4);
    for (int l = 0; l < 4; ++l) {
      v2max = v2max > m4[l] ? v2max : m4[l];
      qmax = qmax > q4[l] ? qmax : q4[l];
    }
  }
#endif
  for (; i < e; ++i) {
    const char s = state[i];
    const bool asleep = s == kAsleepState, spins = (s != kAsleepState) & (s != kBallisticState);
    const double hm = half * im[i];
    const double nvx = vx[i] + hm * fx[i], nvy = vy[i] + hm * fy[i], nvz = vz[i] + hm * fz[i];
    vx[i] = asleep ? vx[i] : nvx; vy[i] = asleep ? vy[i] : nvy; vz[i] = asleep ? vz[i] : nvz;
    const double nv2 = nvx * nvx + nvy * nvy + nvz * nvz;
    const double v2 = asleep ? 0.0 : nv2;
    v2max = v2max > v2 ? v2max : v2;
    const double hi = half * ii[i];
    const double nwx = wx[i] + hi * tx[i], nwy = wy[i] + hi * ty[i], nwz = wz[i] + hi * tz[i];
    wx[i] = spins ? nwx : wx[i]; wy[i] = spins ? nwy : wy[i]; wz[i] = spins ? nwz : wz[i];
    if (sleeping) {
      const double r = radius[i];
      const double w2 = (nwx * nwx + nwy * nwy + nwz * nwz) * r * r;
      const double f2 = fx[i] * fx[i] + fy[i] * fy[i] + fz[i] * fz[i];
      const double fa = acceleration_limit * mass[i];
      const bool slow = (v2 < speed2_limit) & (w2 < speed2_limit) & (f2 < fa * fa);
      const double q = slow ? quiet_time[i] + dt : 0.0;
      quiet_time[i] = spins ? q : quiet_time[i];
      if (s == kAwakeState) qmax = qmax > q ? qmax : q;
    }
  }
  return {v2max, qmax};
}

}  // namespace

DemSystem::DemSystem(MaterialTable materials, SimulationSettings settings)
    : materials_(std::move(materials)), settings_(settings) {
  if (!(settings_.timestep > 0.0)) throw std::invalid_argument("time step must be positive");
  settings_.threads = std::max(1, settings_.threads);
  workers_ = settings_.threads;
  last_dt_ = settings_.timestep;
  Shortcuts& sc = settings_.shortcuts;
  if (sc.max_timestep <= 0.0) sc.max_timestep = settings_.timestep;
}

void DemSystem::wake_all() {
  ++sleep_epoch_;
  for (std::size_t i = 0; i < state_.size(); ++i)
    if (state_[i] == static_cast<char>(GrainState::Asleep)) { state_[i] = static_cast<char>(GrainState::Woken); quiet_time_[i] = 0.0; }
}

std::size_t DemSystem::add_particle(const Vec3& pos, const Vec3& vel, const Vec3& omega, double radius,
                                    int material) {
  if (!(radius > 0.0)) throw std::invalid_argument("particle radius must be positive");
  if (material < 0 || material >= materials_.size()) throw std::invalid_argument("unknown particle material");
  for (const Wall& w : walls_)
    if (!materials_.has_pair(material, w.material))
      throw std::invalid_argument("no interaction between the particle's material and wall " + w.name);
  for (int m : p_.material)
    if (!materials_.has_pair(material, m)) throw std::invalid_argument("no interaction between two particle materials");
  const auto id = static_cast<std::int64_t>(p_.size());
  const std::size_t i = p_.add(id, pos, vel, omega, radius, materials_.material(material).density, material);
  for (auto& s : wall_shear_) s.emplace_back();
  state_.push_back(static_cast<char>(settings_.shortcuts.ballistic ? GrainState::Ballistic : GrainState::Awake));
  ++sleep_epoch_;
  if (settings_.shortcuts.ballistic) ballistic_.push_back(static_cast<int>(i));
  wake_.push_back(0);
  quiet_time_.push_back(0.0);
  in_list_.push_back(settings_.shortcuts.ballistic ? 0 : 1);
  hertz_coefficient_ = 0.0;  // recomputed for the new grain kinds
  if (energy_ref_valid_) {  // a source: the new grain's energy
    const double m = p_.mass[i];
    energy_ref_ += 0.5 * m * dot(vel, vel) + 0.5 * dot(omega, omega) / p_.inv_inertia[i] - m * dot(settings_.gravity, pos);
  }
  if (!settings_.shortcuts.ballistic) {
    invalidate_neighbors();
  } else {
    // A ballistic grain joins the list through check_ballistic_joins(); until
    // then its force is its weight and the list needs no rebuild.
    const Vec3 g = settings_.gravity;
    p_.fx[i] = p_.mass[i] * g.x; p_.fy[i] = p_.mass[i] * g.y; p_.fz[i] = p_.mass[i] * g.z;
    p_.tx[i] = p_.ty[i] = p_.tz[i] = 0.0;
    if (x_at_build_.size() + 1 == p_.size()) {
      x_at_build_.push_back(pos.x); y_at_build_.push_back(pos.y); z_at_build_.push_back(pos.z);
      x_at_forget_.push_back(pos.x); y_at_forget_.push_back(pos.y); z_at_forget_.push_back(pos.z);
    } else {
      need_rebuild_ = true;
    }
  }
  return i;
}

std::size_t DemSystem::add_wall(const Wall& wall) {
  for (int m : p_.material)
    if (!materials_.has_pair(m, wall.material)) throw std::invalid_argument("no interaction for wall " + wall.name);
  walls_.push_back(wall);
  wall_shear_.emplace_back(p_.size());
  wall_candidates_.emplace_back();
  wall_hits_.emplace_back();
  invalidate_neighbors();
  return walls_.size() - 1;
}

namespace {

// Every per-grain array by name (P is ParticleArrays or const ParticleArrays).
template <class P, class F>
void for_each_grain_array(P& p, F&& f) {
  f("x", p.x); f("y", p.y); f("z", p.z);
  f("vx", p.vx); f("vy", p.vy); f("vz", p.vz);
  f("wx", p.wx); f("wy", p.wy); f("wz", p.wz);
  f("fx", p.fx); f("fy", p.fy); f("fz", p.fz);
  f("tx", p.tx); f("ty", p.ty); f("tz", p.tz);
  f("radius", p.radius); f("mass", p.mass); f("inv_mass", p.inv_mass); f("inv_inertia", p.inv_inertia);
  f("material", p.material); f("id", p.id);
}

}  // namespace

// The per-grain and per-build arrays of the dynamic state, by name, for both
// save_state and load_state (one list, so the two cannot drift apart).
template <class Self, class F>
void DemSystem::visit_state_arrays(Self& self, F&& f) {
  f("x_at_build", self.x_at_build_);
  f("y_at_build", self.y_at_build_);
  f("z_at_build", self.z_at_build_);
  f("grain_state", self.state_);
  f("wake", self.wake_);
  f("quiet_time", self.quiet_time_);
  f("ballistic", self.ballistic_);
  f("in_list", self.in_list_);
  f("x_at_forget", self.x_at_forget_);
  f("y_at_forget", self.y_at_forget_);
  f("z_at_forget", self.z_at_forget_);
}

// Renumbers the grains in the order of their cells (a stable counting sort), so
// that a grain's neighbours lie close to it in every array. Runs just before a
// list build: the contact history moves with the grains (NeighborList::renumber),
// the wall candidates and hits are rebuilt anyway.
void DemSystem::sort_grains_by_cell() {
  const int n = static_cast<int>(p_.size());
  if (n < 2) return;
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300}, rmax = 0.0;
  for (int i = 0; i < n; ++i) {
    const double c[3] = {p_.x[i], p_.y[i], p_.z[i]};
    for (int a = 0; a < 3; ++a) { lo[a] = std::min(lo[a], c[a]); hi[a] = std::max(hi[a], c[a]); }
    rmax = std::max(rmax, p_.radius[i]);
  }
  for (int a = 0; a < 3; ++a)
    if (!std::isfinite(lo[a]) || !std::isfinite(hi[a])) return;  // the list build reports it
  const double cell = 2.0 * rmax + settings_.skin;
  long dim[3];
  for (int a = 0; a < 3; ++a) dim[a] = std::min(1L << 20, static_cast<long>((hi[a] - lo[a]) / cell) + 1);
  const long cells = dim[0] * dim[1] * dim[2];
  if (cells > 64L * n + 1024) return;  // a sparse scene: nothing to gain
  std::vector<int> key(n), start(cells + 1, 0);
  for (int i = 0; i < n; ++i) {
    const double c[3] = {p_.x[i], p_.y[i], p_.z[i]};
    long ix[3];
    for (int a = 0; a < 3; ++a) ix[a] = std::min(dim[a] - 1, static_cast<long>((c[a] - lo[a]) / cell));
    key[i] = static_cast<int>((ix[2] * dim[1] + ix[1]) * dim[0] + ix[0]);
    ++start[key[i] + 1];
  }
  for (long c = 0; c < cells; ++c) start[c + 1] += start[c];
  std::vector<int> old_of_new(n), new_of_old(n);
  for (int i = 0; i < n; ++i) {
    const int k = start[key[i]]++;
    old_of_new[k] = i;
    new_of_old[i] = k;
  }
  bool identity = true;
  for (int i = 0; i < n && identity; ++i) identity = new_of_old[i] == i;
  if (identity) return;
  // In place (through a copy): the step holds pointers into these arrays.
  auto permute = [&](auto& v) {
    if (v.size() != static_cast<std::size_t>(n)) return;
    const auto old = v;
    for (int k = 0; k < n; ++k) v[k] = old[old_of_new[k]];
  };
  for_each_grain_array(p_, [&](const char*, auto& v) { permute(v); });
  visit_state_arrays(*this, [&](const char* name, auto& v) {
    if (std::strcmp(name, "ballistic") != 0) permute(v);  // indices, remapped below
  });
  for (auto& s : wall_shear_) permute(s);
  for (int& b : ballistic_) b = new_of_old[b];
  std::sort(ballistic_.begin(), ballistic_.end());
  list_.renumber(new_of_old);
  need_rebuild_ = true;
  rows_packed_ = false;  // packed in the old order
}

void DemSystem::size_packed_rows() {
  const std::size_t n = p_.size();
  packed_xr_.resize(4 * n);
  packed_vm_.resize(4 * n);
  packed_w_.resize(4 * n);
  packed_f_.resize(4 * n);
  packed_t_.resize(4 * n);
}

// The team's split (see TeamSplit): rows cut where the running count of list
// entries and wall candidates (a candidate weighs as much as kWallWeight
// entries: a gap and, mostly, a contact) reaches t / team of the total, then
// cut again with the seam rows' entries weighed more.
void DemSystem::split_team(int team) {
  constexpr int kWallWeight = 4;
  const int rows = static_cast<int>(list_.offset.size()) - 1;
  TeamSplit& s = split_;
  s.team = team;
  s.own.assign(team + 1, 0);
  s.band.assign(team, 0);
  s.reach.assign(team, 0);
  std::vector<std::int64_t>& cost = s.cost;  // kept: no allocation at each list build
  cost.assign(rows + 1, 0);
  for (int i = 0; i < rows; ++i) cost[i + 1] = list_.offset[i + 1] - list_.offset[i];
  for (const std::vector<int>& cand : wall_candidates_)
    for (int i : cand)
      if (i < rows) cost[i + 1] += kWallWeight;
  auto cut = [&] {
    for (int t = 1; t < team; ++t) {
      const std::int64_t target = cost[rows] * t / team;
      const int at = static_cast<int>(std::lower_bound(cost.begin(), cost.end(), target) - cost.begin());
      s.own[t] = std::max(s.own[t - 1], std::min(rows, at));
    }
    s.own[team] = rows;
  };
  auto find_seams = [&] {
    for (int t = 0; t < team; ++t) {
      const int e = s.own[t + 1];
      s.band[t] = s.reach[t] = e;
      if (t + 1 == team) break;  // the last thread's rows reach no later grain
      for (int i = s.own[t]; i < e; ++i) {
        for (int k = list_.offset[i]; k < list_.offset[i + 1]; ++k) {
          const int j = list_.neighbor[k];
          if (j < e) continue;
          s.band[t] = std::min(s.band[t], i);
          s.reach[t] = std::max(s.reach[t], j + 1);
        }
      }
    }
  };
  for (int i = 0; i < rows; ++i) cost[i + 1] += cost[i];
  cut();
  find_seams();
  // The seam rows cost more per entry: their sums go to the buffer one
  // double at a time, and their partners' rows come from the other core.
  // Cut again with each of their entries weighed as 1 + kSeamWeight (2 was
  // measured: on step 4 of the reference case the two threads' waits at the
  // team's barrier came out about even).
  constexpr int kSeamWeight = 2;
  if (team > 1) {
    for (int i = rows; i > 0; --i) cost[i] -= cost[i - 1];  // back to the rows' own costs
    for (int t = 0; t + 1 < team; ++t)
      for (int i = s.band[t]; i < s.own[t + 1]; ++i) cost[i + 1] += kSeamWeight * (list_.offset[i + 1] - list_.offset[i]);
    for (int i = 0; i < rows; ++i) cost[i + 1] += cost[i];
    cut();
    find_seams();
  }
}

void DemSystem::owner_block(int n, int tid, int team, int& b, int& e) const {
  if (team > 1 && split_.team == team && static_cast<int>(split_.own.size()) == team + 1) {
    b = std::min(split_.own[tid], n);
    e = tid + 1 == team ? n : std::min(split_.own[tid + 1], n);  // grains without a row go to the last thread
  } else {
    thread_range(n, tid, team, b, e);
  }
}

// All listed pairs are of one kind when every grain has one material (the
// usual bed): the contact kernel then skips the per-pair table lookup.
void DemSystem::note_one_material() {
  const std::size_t n = p_.size();
  one_material_ = n > 0 ? p_.material[0] : -1;
  for (std::size_t i = 1; i < n && one_material_ >= 0; ++i)
    if (p_.material[i] != one_material_) one_material_ = -1;
}

void DemSystem::rebuild_neighbors() {
  ++sleep_epoch_;  // new rows (and the grains may be renumbered)
  if (settings_.skin <= 0.0 && p_.size() > 0) {
    // Fixed once, from the grains of the first build (an empty system has
    // no pairs whatever the skin, so it waits for grains).
    double rmax = 0.0;
    for (double r : p_.radius) rmax = std::max(rmax, r);
    settings_.skin = automatic_skin(2.0 * rmax);
  }
  if (settings_.sort_every > 0 && diag_.neighbor_rebuilds % settings_.sort_every == 0) sort_grains_by_cell();
  const bool mask = settings_.shortcuts.ballistic;
  try {
    list_.build(p_, settings_.skin, workers(), mask ? in_list_.data() : nullptr);
    note_one_material();
  } catch (const std::runtime_error& e) {
    throw SimulationError(std::string(e.what()) + " at t = " + std::to_string(time_) + " s");
  }
  const std::size_t n = p_.size();
  for (std::size_t w = 0; w < walls_.size(); ++w) {
    auto& cand = wall_candidates_[w];
    cand.clear();
    for (std::size_t i = 0; i < n; ++i) {
      if ((!mask || in_list_[i]) &&
          walls_[w].candidate_gap(p_.position(i), p_.radius[i], settings_.skin) < settings_.skin) {
        cand.push_back(static_cast<int>(i));
      } else {
        wall_shear_[w][i] = Vec3{};  // cannot touch before the next rebuild
      }
    }
    wall_hits_[w].assign(cand.size(), WallHit{});
  }
  // After the wall candidates: a grain on none of their lists is far from
  // every wall, and a grain it returns to flight is on none of them.
  if (mask) return_isolated_to_flight();
  top_at_build_ = -1e300;
  for (std::size_t i = 0; i < n; ++i)
    if (!mask || in_list_[i]) top_at_build_ = std::max(top_at_build_, p_.z[i] + p_.radius[i]);
  x_at_build_ = p_.x; y_at_build_ = p_.y; z_at_build_ = p_.z;
  if (mask) { x_at_forget_ = p_.x; y_at_forget_ = p_.y; z_at_forget_ = p_.z; }
  need_rebuild_ = false;
  split_.team = 0;  // made again from this list at the next force evaluation
  ++diag_.neighbor_rebuilds;
  diag_.neighbor_pairs = list_.pairs();
}

void DemSystem::compute_forces(bool update_history) {
  const Shortcuts& sc = settings_.shortcuts;
  const bool shortcut = sc.sleeping || sc.adaptive_timestep;
  if (settings_.law == ContactLaw::Liggghts) {
    if (shortcut) compute_forces<ContactLaw::Liggghts, true>(update_history);
    else compute_forces<ContactLaw::Liggghts, false>(update_history);
  } else {
    if (shortcut) compute_forces<ContactLaw::Corrected, true>(update_history);
    else compute_forces<ContactLaw::Corrected, false>(update_history);
  }
}

void DemSystem::clear_tally(WallTally& tally) {
  tally.force = Vec3{};
  tally.torque = Vec3{};
  tally.contacts = 0;
  for (auto& b : tally.bin_force) b = Vec3{};
  for (auto& b : tally.bin_normal_force) b = 0.0;
}

// The touching contacts among wall w's candidates [cb, ce), summed into tally
// in candidate order (cleared first; its bins as the wall's).
void DemSystem::tally_hits(std::size_t w, int cb, int ce, WallTally& tally) const {
  const Wall& wall = walls_[w];
  const auto& cand = wall_candidates_[w];
  const auto& hits = wall_hits_[w];
  clear_tally(tally);
  const int nbins = static_cast<int>(tally.bin_force.size());
  for (int c = cb; c < ce; ++c) {
    const WallHit& h = hits[c];
    if (!h.touching) continue;
    tally.force += h.force;
    tally.torque += cross(h.point - wall.point, h.force);
    ++tally.contacts;
    if (nbins > 0) {
      const int b = static_cast<int>(std::floor((p_.z[cand[c]] - tally.bin_z0) / tally.bin_dz));
      if (b >= 0 && b < nbins) {
        tally.bin_force[b] += h.force;
        tally.bin_normal_force[b] -= dot(h.force, h.normal);
      }
    }
  }
}

// Shortcut = sleeping or adaptive dt: the variant that skips frozen pairs,
// raises wake requests and tracks the stiffest contact. The brute-force
// variant carries none of that in its loop.
template <ContactLaw Law, bool Shortcut>
void DemSystem::compute_forces(bool update_history) {
  const int n = static_cast<int>(p_.size());
  const int rows = static_cast<int>(list_.offset.size()) - 1;  // grains added ballistically have none yet
  const int nt = team_threads();
  const double dt = last_dt_;
  const Shortcuts& sc = settings_.shortcuts;
  const bool sleeping = Shortcut && sc.sleeping;
  const bool adaptive = Shortcut && sc.adaptive_timestep;
  const double g_mag = norm(settings_.gravity);
  const char* state = state_.data();
  constexpr char kAsleep = static_cast<char>(GrainState::Asleep);
  thread_buffers_.resize(nt);
  thread_tallies_.resize(nt);
  for (auto& t : thread_tallies_) t.resize(walls_.size());
  pair_scratch_.resize(nt);
  wall_touch_.resize(nt);
  // The shortcut variant runs the four-wide kernel too: its extra duties are
  // the reference loads and the stiffest contact, which the kernel keeps, and
  // the wake tests of pairs with a sleeping grain, which rows near a sleeping
  // grain leave to the one-pair-at-a-time loop.
  const bool none_asleep = !sleeping || n == 0 || std::memchr(state, kAsleep, static_cast<std::size_t>(n)) == nullptr;
  const bool four_wide = settings_.four_wide_contacts;
  if (four_wide && !none_asleep && row_near_sleeper_epoch_ != sleep_epoch_) {
    row_near_sleeper_.assign(static_cast<std::size_t>(std::max(rows, 0)), 0);
    for (int i = 0; i < rows; ++i) {
      bool t = state[i] == kAsleep;
      for (int k = list_.offset[i]; k < list_.offset[i + 1]; ++k) t |= state[list_.neighbor[k]] == kAsleep;
      row_near_sleeper_[i] = t;
    }
    row_near_sleeper_epoch_ = sleep_epoch_;
  }
  const char* near_sleeper = row_near_sleeper_.data();
  const PairCoefficients* one_kind = one_material_ >= 0 ? &materials_.pair(one_material_, one_material_) : nullptr;
  // The half kick and drift just before may have packed the rows and started
  // the packed sums at the weight (kick_drift_pack); that holds for this
  // evaluation only.
  const bool rows_packed = four_wide && rows_packed_;
  rows_packed_ = false;
  if (four_wide) {
    // A grain's x, y, z, r side by side (and vx, vy, vz, m and wx, wy, wz):
    // the contact loop reads them for a grain j anywhere in the bed, one
    // 32-byte load each instead of four scattered ones. (The w rows carry 1/m.)
    // Each thread packs its share of the grains at the start of the team.
    size_packed_rows();
  }
  auto pack = [&](int b, int e) {
    pack_rows(p_.x.data() + b, p_.y.data() + b, p_.z.data() + b, p_.radius.data() + b, packed_xr_.data() + 4 * b, e - b);
    pack_rows(p_.vx.data() + b, p_.vy.data() + b, p_.vz.data() + b, p_.mass.data() + b, packed_vm_.data() + 4 * b, e - b);
    pack_rows(p_.wx.data() + b, p_.wy.data() + b, p_.wz.data() + b, p_.inv_mass.data() + b, packed_w_.data() + 4 * b,
              e - b);
  };
  thread_max_overlap_.assign(nt, 0.0);
  thread_omega2_.assign(nt, 0.0);
  auto request_wake = [&](int i) { std::atomic_ref<char>(wake_[i]).store(1, std::memory_order_relaxed); };

  // Particle-wall contact c of wall w; returns its overlap ratio. Each particle
  // appears once per wall, so a wall's loop is race-free.
  auto wall_contact = [&](std::size_t w, int c, double& omega2) -> double {
    const Wall& wall = walls_[w];
    const auto& cand = wall_candidates_[w];
    auto& shear_hist = wall_shear_[w];
    auto& hits = wall_hits_[w];
    const int i = cand[c];
    const double ri = p_.radius[i];
    const bool frozen = sleeping && state[i] == kAsleep;
    // A sleeping grain's wall contact is frozen: reuse it (after a rebuild it
    // is recomputed once, without advancing its history).
    if (frozen && hits[c].valid) return 0.0;
    Vec3 nrm;
    const double gap = wall.surface_gap(p_.position(i), ri, nrm);
    if (gap >= 0.0) {
      shear_hist[i] = Vec3{};
      hits[c].touching = false;
      hits[c].valid = true;
      return 0.0;
    }
    const double overlap = -gap;
    ContactState s;
    s.normal = nrm;
    s.overlap = overlap;
    s.v_rel = p_.velocity(i);
    const double ci = ri - 0.5 * overlap;
    s.w_lever = p_.angular_velocity(i) * ci;
    s.r_eff = ri;
    s.m_eff = p_.mass[i];
    const PairCoefficients& pc = materials_.pair(p_.material[i], wall.material);
    const ContactForce cf = hertz_history<Law>(pc, s, dt, shear_hist[i], update_history && !frozen);
    if (adaptive) {
      const double sq = std::sqrt(s.r_eff * overlap);
      omega2 = std::max(omega2, pc.step_stiffness * sq / s.m_eff);
    }
    const Vec3 tq = cross(s.normal, cf.tangential);
    p_.fx[i] += cf.force.x; p_.fy[i] += cf.force.y; p_.fz[i] += cf.force.z;
    p_.tx[i] -= ci * tq.x; p_.ty[i] -= ci * tq.y; p_.tz[i] -= ci * tq.z;
    hits[c] = {-cf.force, p_.position(i) - nrm * (ri - 0.5 * overlap), nrm, true, true};
    return overlap / ri;
  };
  // Wall candidates [cb, ce) of wall w; returns the largest overlap ratio.
  // Four-wide: a first pass finds each candidate's gap (a sleeping grain's
  // contact goes to wall_contact as it is), and the touching ones go through
  // hertz_law_x4 four at a time with R* = r_i and m* = m_i, the operations of
  // wall_contact's hertz_history() lane by lane (so the results are its own).
  auto wall_block = [&](std::size_t w, int cb, int ce, int tid, double& omega2) -> double {
    double ratio = 0.0;
#ifdef __AVX2__
    if (four_wide) {
      const Wall& wall = walls_[w];
      const auto& cand = wall_candidates_[w];
      auto& shear_hist = wall_shear_[w];
      auto& hits = wall_hits_[w];
      detail::WallTouchScratch& t = wall_touch_[tid];
      t.start(ce - cb);
      for (int c = cb; c < ce; ++c) {
        const int i = cand[c];
        if (sleeping && state[i] == kAsleep) {
          ratio = std::max(ratio, wall_contact(w, c, omega2));
          continue;
        }
        Vec3 nrm;
        const double gap = wall.surface_gap(p_.position(i), p_.radius[i], nrm);
        if (gap >= 0.0) {
          shear_hist[i] = Vec3{};
          hits[c].touching = false;
          hits[c].valid = true;
          continue;
        }
        t.push(c, nrm, -gap);
      }
      const int nc = t.size;
      if (nc == 0) return ratio;
      t.pad();  // spare lanes repeat the last contact; only real ones are applied
      const double *xr = packed_xr_.data(), *vm = packed_vm_.data(), *wq = packed_w_.data();
      const PairCoefficients* wall_kind = one_material_ >= 0 ? &materials_.pair(one_material_, wall.material) : nullptr;
      for (int q = 0; q < nc; q += 4) {
        const int lanes = std::min(4, nc - q);
        int ii[4];
        const PairCoefficients* pcs[4];
        for (int l = 0; l < 4; ++l) {
          ii[l] = cand[t.c[q + l]];
          pcs[l] = wall_kind ? wall_kind : &materials_.pair(p_.material[ii[l]], wall.material);
        }
        V4 a[4], va[4], wa[4];
        load_columns(xr, ii, a); load_columns(vm, ii, va); load_columns(wq, ii, wa);
        const V4 overlap = _mm256_loadu_pd(t.overlap.data() + q);
        const V4 ci = a[3] - v4(0.5) * overlap;
        const FourStates st{_mm256_loadu_pd(t.nx.data() + q), _mm256_loadu_pd(t.ny.data() + q),
                            _mm256_loadu_pd(t.nz.data() + q), overlap, va[0], va[1], va[2], wa[0] * ci, wa[1] * ci,
                            wa[2] * ci, a[3], va[3]};
        FourContacts o;
        const Vec3 &s0 = shear_hist[ii[0]], &s1 = shear_hist[ii[1]], &s2 = shear_hist[ii[2]], &s3 = shear_hist[ii[3]];
        o.sx = _mm256_set_pd(s3.x, s2.x, s1.x, s0.x);
        o.sy = _mm256_set_pd(s3.y, s2.y, s1.y, s0.y);
        o.sz = _mm256_set_pd(s3.z, s2.z, s1.z, s0.z);
        V4 sqrt_rd, stiffness;
        hertz_law_x4<Law>(st, pcs, wall_kind, dt, update_history, o, sqrt_rd, stiffness);
        if (adaptive) {
          const V4 w2 = stiffness * sqrt_rd / va[3];  // spare lanes repeat a real contact
          omega2 = std::max(omega2, std::max(std::max(w2[0], w2[1]), std::max(w2[2], w2[3])));
        }
        for (int l = 0; l < lanes; ++l) {
          const int c = t.c[q + l], i = ii[l];
          const double overlap_l = t.overlap[q + l], ri = p_.radius[i];
          const double ci_l = ri - 0.5 * overlap_l;
          shear_hist[i] = Vec3{o.sx[l], o.sy[l], o.sz[l]};
          p_.fx[i] += o.fx[l]; p_.fy[i] += o.fy[l]; p_.fz[i] += o.fz[l];
          p_.tx[i] -= ci_l * o.qx[l]; p_.ty[i] -= ci_l * o.qy[l]; p_.tz[i] -= ci_l * o.qz[l];
          const Vec3 nrm{t.nx[q + l], t.ny[q + l], t.nz[q + l]};
          hits[c] = {Vec3{-o.fx[l], -o.fy[l], -o.fz[l]}, p_.position(i) - nrm * (ri - 0.5 * overlap_l), nrm, true, true};
          ratio = std::max(ratio, overlap_l / ri);
        }
      }
      return ratio;
    }
#endif
    for (int c = cb; c < ce; ++c) ratio = std::max(ratio, wall_contact(w, c, omega2));
    return ratio;
  };
  // Particle-particle contacts: each thread owns a contiguous block of rows
  // (and their grains, see TeamSplit); what reaches other threads' grains is
  // summed in thread order, so the result is bit-identical for a given thread
  // count.
  // The four-wide kernel adds into the packed sums; its grains' f and t are
  // copied out of them before the walls add theirs.
#ifdef __AVX2__
  const bool packed_sums = four_wide;
#else
  const bool packed_sums = false;
#endif
  auto packed_to_arrays = [&](int b, int e) {
    unpack_rows(packed_f_.data(), p_.fx.data(), p_.fy.data(), p_.fz.data(), b, e);
    unpack_rows(packed_t_.data(), p_.tx.data(), p_.ty.data(), p_.tz.data(), b, e);
  };
  // The work is cut into `team` blocks (the split, which fixes every sum's
  // order) and run by up to that many threads (the workers); a worker runs
  // blocks w, w + workers, ... So the results depend on the team alone.
  const int team = nt;
  const int team_size = team;
  // Packing uses equal shares: the split may be made again just below, and a
  // block that read it while it was rewritten would miss grains (this is
  // rare: the first evaluation, and after the grains are sorted).
  const bool repack = four_wide && !rows_packed;
  auto pack_block = [&](int tid) {
    int pb, pe;
    thread_range(n, tid, team, pb, pe);
    pack(pb, pe);
  };
  auto make_split = [&] {
    if (team > 1 && split_.team != team) split_team(team);
  };
  // Block tid's pairs and wall contacts: everything up to the seam sums.
  auto forces_block = [&](int tid) {
    // A team of one accumulates straight into the particle arrays (no buffer
    // to clear, no reduction pass); a larger team into its own grains and,
    // for the rows that reach later threads' grains, into its buffer.
    const bool direct = team == 1;
    // f4, t4: the packed sums (see packed_f_), for the kernel's own grains.
    struct Sums { double *fx, *fy, *fz, *tx, *ty, *tz, *f4 = nullptr, *t4 = nullptr; };
    const Sums grains{p_.fx.data(), p_.fy.data(), p_.fz.data(), p_.tx.data(), p_.ty.data(), p_.tz.data(),
                      packed_sums ? packed_f_.data() : nullptr, packed_sums ? packed_t_.data() : nullptr};
    Sums buffer = grains;
    buffer.f4 = buffer.t4 = nullptr;
    int begin = 0, end = rows, band = rows, own_end = n;
    if (!direct) {
      begin = split_.own[tid];
      end = split_.own[tid + 1];
      band = split_.band[tid];
      own_end = tid + 1 == team ? n : end;  // grains without a row (in flight) go to the last thread
      // Kept zero between steps: the owners clear what they have added.
      std::vector<double>& buf = thread_buffers_[tid];
      if (buf.size() != 6 * static_cast<std::size_t>(n)) buf.assign(6 * static_cast<std::size_t>(n), 0.0);
      buffer.fx = buf.data();
      buffer.fy = buffer.fx + n; buffer.fz = buffer.fy + n;
      buffer.tx = buffer.fz + n; buffer.ty = buffer.tx + n; buffer.tz = buffer.ty + n;
    }
    // The thread's own grains start at their weight (unless the kick-drift
    // pass did that, for every grain).
    if (!rows_packed) {
      const Vec3 g = settings_.gravity;
      if (packed_sums) {
        for (int i = begin; i < own_end; ++i)
          start_packed_sums(packed_f_.data(), packed_t_.data(), static_cast<std::size_t>(i), p_.mass[i], g);
      } else {
        for (int i = begin; i < own_end; ++i) {
          p_.fx[i] = p_.mass[i] * g.x; p_.fy[i] = p_.mass[i] * g.y; p_.fz[i] = p_.mass[i] * g.z;
          p_.tx[i] = p_.ty[i] = p_.tz[i] = 0.0;
        }
      }
    }
    double max_ratio = 0.0, omega2 = 0.0;
    // One pair at a time, with the wake tests (rows [rb, re)).
    auto scalar_rows = [&](int rb, int re, const Sums& out) {
      double *bfx = out.fx, *bfy = out.fy, *bfz = out.fz, *btx = out.tx, *bty = out.ty, *btz = out.tz;
      for (int i = rb; i < re; ++i) {
        const double xi = p_.x[i], yi = p_.y[i], zi = p_.z[i], ri = p_.radius[i];
        const int mi = p_.material[i];
        const bool i_asleep = sleeping && state[i] == kAsleep;
        for (int k = list_.offset[i]; k < list_.offset[i + 1]; ++k) {
          const int j = list_.neighbor[k];
          const bool j_asleep = sleeping && state[j] == kAsleep;
          // Two sleeping grains: the contact is frozen (force, history, flag).
          if (i_asleep && j_asleep) continue;
          const double dx = xi - p_.x[j], dy = yi - p_.y[j], dz = zi - p_.z[j];
          const double rsum = ri + p_.radius[j];
          const double r2 = dx * dx + dy * dy + dz * dz;
          const bool was_touching = list_.touching[k];
          list_.touching[k] = r2 < rsum * rsum;
          if (r2 >= rsum * rsum) {
            // LIGGGHTS 3.8 keeps a separated pair's spring until the next rebuild
            // (a quick re-contact resumes it); the corrected law forgets it at once.
            if constexpr (Law == ContactLaw::Corrected) list_.shear_x[k] = list_.shear_y[k] = list_.shear_z[k] = 0.0;
            if (sleeping) {
              // A contact that let go of a sleeping grain changes its load.
              if (was_touching && (i_asleep || j_asleep)) {
                const int q = i_asleep ? i : j;
                if (list_.normal_ref[k] > sc.wake_force * p_.mass[q] * g_mag) request_wake(q);
              }
              list_.normal_ref[k] = 0.0;
            }
            continue;
          }
          const double r = std::sqrt(r2);
          const double overlap = rsum - r;
          const double rj = p_.radius[j];
          max_ratio = std::max(max_ratio, overlap / std::min(ri, rj));
          ContactState s;
          s.normal = Vec3{dx, dy, dz} * (1.0 / r);
          s.overlap = overlap;
          s.v_rel = Vec3{p_.vx[i] - p_.vx[j], p_.vy[i] - p_.vy[j], p_.vz[i] - p_.vz[j]};
          const double ci = ri - 0.5 * overlap, cj = rj - 0.5 * overlap;
          s.w_lever = Vec3{ci * p_.wx[i] + cj * p_.wx[j], ci * p_.wy[i] + cj * p_.wy[j], ci * p_.wz[i] + cj * p_.wz[j]};
          // R* and m* from one division.
          const double mi_ = p_.mass[i], mj_ = p_.mass[j], msum = mi_ + mj_;
          const double inv = 1.0 / (rsum * msum);
          s.r_eff = ri * rj * msum * inv;
          s.m_eff = mi_ * mj_ * rsum * inv;
          Vec3 shear{list_.shear_x[k], list_.shear_y[k], list_.shear_z[k]};
          const PairCoefficients& pc = materials_.pair(mi, p_.material[j]);
          const ContactForce cf = hertz_history<Law>(pc, s, dt, shear, update_history);
          list_.shear_x[k] = shear.x; list_.shear_y[k] = shear.y; list_.shear_z[k] = shear.z;
          if constexpr (Shortcut) {
            if (adaptive) {
              const double sq = std::sqrt(s.r_eff * overlap);
              // 1/m* = 1/m_i + 1/m_j (no division)
              omega2 = std::max(omega2, pc.step_stiffness * sq *
                                            (p_.inv_mass[i] + p_.inv_mass[j]));
            }
            if (sleeping) {
              const double fn = dot(cf.force, s.normal);
              if (i_asleep || j_asleep) {
                // One side sleeps: wake it on a new contact (an impact) or a
                // load change beyond the threshold; otherwise keep the reference.
                const int q = i_asleep ? i : j;
                if (!was_touching || std::fabs(fn - list_.normal_ref[k]) > sc.wake_force * p_.mass[q] * g_mag) request_wake(q);
              } else {
                list_.normal_ref[k] = fn;
              }
            }
          }
          const Vec3 tq = cross(s.normal, cf.tangential);
          // Into the packed sums or the arrays: one set of updates either way
          // (two would let the compiler share the products and fuse none).
          double *fi[3], *fj[3], *ti[3], *tj[3];
          if (out.f4) {
            for (int c = 0; c < 3; ++c) {
              fi[c] = out.f4 + 4 * i + c; fj[c] = out.f4 + 4 * j + c;
              ti[c] = out.t4 + 4 * i + c; tj[c] = out.t4 + 4 * j + c;
            }
          } else {
            fi[0] = bfx + i; fi[1] = bfy + i; fi[2] = bfz + i; fj[0] = bfx + j; fj[1] = bfy + j; fj[2] = bfz + j;
            ti[0] = btx + i; ti[1] = bty + i; ti[2] = btz + i; tj[0] = btx + j; tj[1] = bty + j; tj[2] = btz + j;
          }
          *fi[0] += cf.force.x; *fi[1] += cf.force.y; *fi[2] += cf.force.z;
          *fj[0] -= cf.force.x; *fj[1] -= cf.force.y; *fj[2] -= cf.force.z;
          *ti[0] -= ci * tq.x; *ti[1] -= ci * tq.y; *ti[2] -= ci * tq.z;
          *tj[0] -= cj * tq.x; *tj[1] -= cj * tq.y; *tj[2] -= cj * tq.z;
        }
      }
    };
    if (four_wide) {
      auto kernel = [&](int rb, int re, const Sums& out) {
        if (re <= rb) return;
        auto run = [&](auto track) {
          return pair_contacts_block<Law, decltype(track)::value>(
              packed_xr_.data(), packed_vm_.data(), packed_w_.data(), p_.x.data(), p_.y.data(), p_.z.data(),
              p_.vx.data(), p_.vy.data(), p_.vz.data(), p_.wx.data(), p_.wy.data(), p_.wz.data(), p_.radius.data(),
              p_.mass.data(), p_.material.data(), list_.offset.data(), list_.row.data(), list_.neighbor.data(),
              list_.touching.data(), list_.shear_x.data(), list_.shear_y.data(), list_.shear_z.data(),
              materials_.pair_data(), materials_.pair_stride(), one_kind, out.fx, out.fy, out.fz, out.tx, out.ty, out.tz,
              out.f4, out.t4, pair_scratch_[tid],
              rb, re, dt, update_history, sleeping ? list_.normal_ref.data() : nullptr, p_.inv_mass.data(),
              omega2);
        };
        double r;
        if constexpr (Shortcut) r = run(std::true_type{});
        else r = run(std::false_type{});
        max_ratio = std::max(max_ratio, r);
      };
      auto rows_into = [&](int rb, int re, const Sums& out) {
        if (none_asleep) {
          kernel(rb, re, out);
          return;
        }
        // A few grains asleep (they fall asleep one by one while a pour goes
        // on): the rows whose entries touch a sleeping grain take the
        // one-pair-at-a-time loop with its wake tests, the runs of rows
        // between them the kernel. Rows stay in list order, and the kernel is
        // bit for bit the one-pair loop, so the sums are those of the scalar
        // loop.
        for (int r = rb; r < re;) {
          int s = r;
          while (s < re && !near_sleeper[s]) ++s;
          kernel(r, s, out);
          int t = s;
          while (t < re && near_sleeper[t]) ++t;
          scalar_rows(s, t, out);
          r = t;
        }
      };
      rows_into(begin, band, grains);
      if (packed_sums) packed_to_arrays(begin, own_end);
      rows_into(band, end, buffer);
      if (!adaptive) omega2 = 0.0;
    } else {
      scalar_rows(begin, band, grains);
      scalar_rows(band, end, buffer);
    }
    thread_max_overlap_[tid] = max_ratio;
    thread_omega2_[tid] = omega2;
    // The walls of the thread's own grains (the candidates are in grain
    // order), so no two threads add to one grain and no wall waits for another.
    double wall_ratio = 0.0, wall_w2 = 0.0;
    for (std::size_t w = 0; w < walls_.size(); ++w) {
      const std::vector<int>& cand = wall_candidates_[w];
      int cb = 0, ce = static_cast<int>(cand.size());
      if (!direct) {
        cb = static_cast<int>(std::lower_bound(cand.begin(), cand.end(), begin) - cand.begin());
        ce = static_cast<int>(std::lower_bound(cand.begin(), cand.end(), own_end) - cand.begin());
      }
      wall_ratio = std::max(wall_ratio, wall_block(w, cb, ce, tid, wall_w2));
      // While the contacts are in this core's cache: its share of the tally.
      WallTally& tally = direct ? walls_[w].tally : thread_tallies_[tid][w];
      if (!direct) {
        tally.bin_z0 = walls_[w].tally.bin_z0;
        tally.bin_dz = walls_[w].tally.bin_dz;
        tally.bin_force.resize(walls_[w].tally.bin_force.size());
        tally.bin_normal_force.resize(walls_[w].tally.bin_normal_force.size());
      }
      tally_hits(w, cb, ce, tally);
    }
    thread_max_overlap_[tid] = std::max(thread_max_overlap_[tid], wall_ratio);
    thread_omega2_[tid] = std::max(thread_omega2_[tid], wall_w2);
  };
  // Once every block's pairs are in: each owner adds the buffered pairs of
  // its grains, in block order (deterministic for a given team), and clears them.
  auto seam_block = [&](int tid) {
    double* const grains[6] = {p_.fx.data(), p_.fy.data(), p_.fz.data(), p_.tx.data(), p_.ty.data(), p_.tz.data()};
    const int begin = split_.own[tid], own_end = tid + 1 == team ? n : split_.own[tid + 1];
    for (int t = 0; t < team; ++t) {
      const int lo = std::max(begin, split_.band[t]), hi = std::min(own_end, split_.reach[t]);
      double* b = thread_buffers_[t].data();
      for (int c = 0; c < 6; ++c) {
        double* __restrict bc = b + static_cast<std::size_t>(c) * n;
        double* __restrict fc = grains[c];
        for (int i = lo; i < hi; ++i) {
          fc[i] += bc[i];
          bc[i] = 0.0;
        }
      }
    }
  };
  const int workers = std::min(team, workers_);
  if (workers <= 1) {
    // One thread runs every block in order: the sums of a team of `team`.
    if (repack) pack(0, n);
    make_split();
    for (int b = 0; b < team; ++b) forces_block(b);
    if (team > 1)
      for (int b = 0; b < team; ++b) seam_block(b);
  } else {
    // split_team_was is read before the team, so every thread takes the same branch.
    const int split_team_was = split_.team;
#pragma omp parallel num_threads(workers)
    {
      // The runtime may give fewer threads than asked (OMP_THREAD_LIMIT,
      // nesting): the workers we really have share the blocks.
      const int nw = omp_get_num_threads(), w = omp_get_thread_num();
      if (repack)
        for (int b = w; b < team; b += nw) pack_block(b);
      // The split is made again after a list build; the single's barrier also
      // ends the packing. Otherwise the threads go on: each reads the others'
      // rows, which the kick-drift pass wrote before this team began.
      if (repack || split_team_was != team) {
#pragma omp single
        make_split();
      }
      for (int b = w; b < team; b += nw) forces_block(b);
#pragma omp barrier
      for (int b = w; b < team; b += nw) seam_block(b);
    }
  }

  // Wall tallies: a team of one summed them into the walls in candidate
  // (grain) order; a larger team's threads summed their own grains' contacts,
  // added here in thread order (deterministic for a given team).
  if (team_size > 1) {
    for (std::size_t w = 0; w < walls_.size(); ++w) {
      WallTally& tally = walls_[w].tally;
      clear_tally(tally);
      for (int t = 0; t < team_size; ++t) {
        const WallTally& part = thread_tallies_[t][w];
        tally.force += part.force;
        tally.torque += part.torque;
        tally.contacts += part.contacts;
        for (std::size_t b = 0; b < tally.bin_force.size(); ++b) {
          tally.bin_force[b] += part.bin_force[b];
          tally.bin_normal_force[b] += part.bin_normal_force[b];
        }
      }
    }
  }
  double m = 0.0, w2 = 0.0;
  for (int t = 0; t < team_size; ++t) { m = std::max(m, thread_max_overlap_[t]); w2 = std::max(w2, thread_omega2_[t]); }
  diag_.max_overlap_ratio = m;
  omega2_max_ = w2;
  forces_valid_ = true;
  if (!(m <= settings_.max_overlap_ratio)) throw SimulationError(describe_overlap(m));  // also catches NaN
}

// The message for an excessive overlap: the worst contact (found by a serial
// scan, on this rare path only), its closing speed, and whether the time step
// is above the Hertz bound for that pair at that speed (the likely cause).
std::string DemSystem::describe_overlap(double worst_ratio) const {
  std::ostringstream os;
  os.precision(3);
  double best = -1.0, speed = 0.0, bound = 0.0;
  std::string who;
  auto consider = [&](double ratio, double v, const PairCoefficients& pc, double r_eff, double m_eff, const std::string& name) {
    if (!(ratio > best)) return;
    best = ratio;
    speed = v;
    who = name;
    bound = v > 0.0 ? kHertzFraction * hertz_contact_time(pc.effective_youngs, r_eff, m_eff, v) : 0.0;
  };
  const int rows = static_cast<int>(list_.offset.size()) - 1;
  for (int i = 0; i < rows; ++i)
    for (int k = list_.offset[i]; k < list_.offset[i + 1]; ++k) {
      const int j = list_.neighbor[k];
      const Vec3 d = p_.position(i) - p_.position(j);
      const double r = norm(d), rsum = p_.radius[i] + p_.radius[j];
      if (r >= rsum) continue;
      const double v = r > 0 ? std::fabs(dot(p_.velocity(i) - p_.velocity(j), d * (1.0 / r))) : norm(p_.velocity(i) - p_.velocity(j));
      consider((rsum - r) / std::min(p_.radius[i], p_.radius[j]), v, materials_.pair(p_.material[i], p_.material[j]),
               p_.radius[i] * p_.radius[j] / rsum, p_.mass[i] * p_.mass[j] / (p_.mass[i] + p_.mass[j]),
               "grains " + std::to_string(p_.id[i]) + " and " + std::to_string(p_.id[j]));
    }
  for (std::size_t w = 0; w < walls_.size(); ++w)
    for (int i : wall_candidates_[w]) {
      Vec3 n;
      const double gap = walls_[w].surface_gap(p_.position(i), p_.radius[i], n);
      if (gap >= 0.0) continue;
      consider(-gap / p_.radius[i], std::fabs(dot(p_.velocity(i), n)), materials_.pair(p_.material[i], walls_[w].material),
               p_.radius[i], p_.mass[i], "grain " + std::to_string(p_.id[i]) + " and wall " + walls_[w].name);
    }
  os << "excessive overlap at t = " << time_ << " s (step " << steps_ << "): ";
  if (best >= 0.0) os << who << " overlap by ";
  os << worst_ratio * 100.0 << "% of the smaller radius (limit " << settings_.max_overlap_ratio * 100.0 << "%)";
  if (best >= 0.0) {
    os << " at a closing speed of " << speed << " m/s; ";
    if (bound > 0.0 && last_dt_ > bound)
      os << "likely cause: dt " << last_dt_ << " s is above the Hertz bound " << bound << " s for that pair at that speed";
    else
      os << "likely cause: overlapping input, or a load beyond what the contact stiffness can carry at this radius";
  } else {
    os << "; the state may be non-finite (blow-up)";
  }
  return os.str();
}

// The next step's length: the hard bound, or less when the stiffest current
// contact or the fastest grain (a coming impact) needs it.
double DemSystem::choose_timestep() {
  const Shortcuts& sc = settings_.shortcuts;
  if (!sc.adaptive_timestep) return settings_.timestep;
  if (hertz_coefficient_ <= 0.0) {
    // Stiffest pair among the grain kinds present (and the walls), at 1 m/s.
    hertz_coefficient_ = 1e300;
    std::vector<std::pair<int, double>> kinds;
    for (std::size_t i = 0; i < p_.size(); ++i) {
      bool seen = false;
      for (auto& k : kinds)
        if (k.first == p_.material[i]) { k.second = std::min(k.second, p_.radius[i]); seen = true; }
      if (!seen) kinds.emplace_back(p_.material[i], p_.radius[i]);
    }
    for (const auto& a : kinds) {
      const double ma = materials_.material(a.first).density * 4.0 / 3.0 * M_PI * a.second * a.second * a.second;
      for (const auto& b : kinds) {
        const double mb = materials_.material(b.first).density * 4.0 / 3.0 * M_PI * b.second * b.second * b.second;
        hertz_coefficient_ = std::min(hertz_coefficient_, hertz_contact_time(materials_.pair(a.first, b.first).effective_youngs,
                                                                             a.second * b.second / (a.second + b.second),
                                                                             ma * mb / (ma + mb), 1.0));
      }
      for (const Wall& w : walls_)
        hertz_coefficient_ = std::min(hertz_coefficient_,
                                      hertz_contact_time(materials_.pair(a.first, w.material).effective_youngs, a.second, ma, 1.0));
    }
  }
  double dt = sc.max_timestep;
  if (omega2_max_ > 0.0) dt = std::min(dt, sc.oscillation_fraction / std::sqrt(omega2_max_));
  const double v = 2.0 * diag_.max_speed;  // closing speed of two grains at most
  if (v > 0.0 && hertz_coefficient_ < 1e300) dt = std::min(dt, sc.hertz_fraction * hertz_coefficient_ * std::pow(v, -0.2));
  return dt;
}

// With the LIGGGHTS law a separated pair keeps its spring until the next list
// build. Brute force builds the list whenever any grain, falling ones too, has
// moved half a skin; with the poured grains outside the list the builds are
// rarer, and springs would live longer. So the same rule, over the awake and
// the ballistic grains since the last build or forget, forgets the springs of
// the pairs not touching, as that build would have, without building.
void DemSystem::forget_separated_springs() {
  list_.forget_separated();
  x_at_forget_ = p_.x; y_at_forget_ = p_.y; z_at_forget_ = p_.z;
  ++diag_.spring_forgets;
}

// At a list build, an awake grain with no other grain and no wall within a
// skin flies on its parabola again: after a collision in the air or a bounce
// off the bed it would otherwise fall through the list, and its displacement
// would decide the list builds of the whole bed every few tens of steps. It
// touched nothing at the last force evaluation (a partner would be within the
// skin now), so its force was its weight and the flight goes on bit for bit.
// Called after the build's wall candidate lists: a grain on none of them has
// no wall within a skin.
void DemSystem::return_isolated_to_flight() {
  const int n = static_cast<int>(p_.size());
  std::vector<int>& entries = entries_of_grain_;
  entries.assign(n, 0);
  const std::size_t m = list_.pairs();
  for (std::size_t k = 0; k < m; ++k) { ++entries[list_.row[k]]; ++entries[list_.neighbor[k]]; }
  for (const std::vector<int>& cand : wall_candidates_)  // within a skin of a wall (this build's lists)
    for (int i : cand) ++entries[i];
  constexpr char kAwake = static_cast<char>(GrainState::Awake);
  bool any = false;
  for (int i = 0; i < n; ++i) {
    if (state_[i] != kAwake || !in_list_[i] || entries[i] != 0) continue;
    state_[i] = static_cast<char>(GrainState::Ballistic);
    in_list_[i] = 0;
    quiet_time_[i] = 0.0;
    ballistic_.push_back(i);
    any = true;
  }
  if (any) std::sort(ballistic_.begin(), ballistic_.end());
}

// A ballistic grain joins the DEM (the list is rebuilt this step) when it comes
// within one skin of a listed grain or a wall, or when another ballistic grain
// within a skin is on course to touch it. Under gravity alone their relative
// motion is a straight line: receding pairs can never touch, and an
// approaching pair touches only if that line passes closer than the sum of the
// radii. (Grains poured in a stream often close in on each other without
// touching: joined high up, they would fall through the list and force a list
// build every few tens of steps.)
void DemSystem::check_ballistic_joins() {
  if (ballistic_.empty()) return;
  const double skin = settings_.skin > 0.0 ? settings_.skin : automatic_skin(2.0 * p_.radius[ballistic_[0]]);
  const std::size_t nb = ballistic_.size();
  // Pairs on course to touch, each pair tested once, in order of height: a
  // pair further apart in z than the largest cutoff ends the inner loop, so
  // the stream of poured grains costs about one test per grain, not nb^2.
  std::vector<int>& order = ballistic_order_;  // reused: no allocation in the step
  order.resize(nb);
  double rmax = 0.0;
  for (std::size_t a = 0; a < nb; ++a) { order[a] = static_cast<int>(a); rmax = std::max(rmax, p_.radius[ballistic_[a]]); }
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    const double za = p_.z[ballistic_[a]], zb = p_.z[ballistic_[b]];
    return za < zb || (za == zb && a < b);
  });
  std::vector<char>& on_course = ballistic_on_course_;
  on_course.assign(nb, 0);
  const double cut_max = 2.0 * rmax + skin;
  for (std::size_t a = 0; a < nb; ++a) {
    const int i = ballistic_[order[a]];
    for (std::size_t b = a + 1; b < nb; ++b) {
      const int j = ballistic_[order[b]];
      const double dz = p_.z[i] - p_.z[j];
      if (!(-dz < cut_max)) break;
      const double dx = p_.x[i] - p_.x[j], dy = p_.y[i] - p_.y[j], cut = p_.radius[i] + p_.radius[j] + skin;
      const double d2 = dx * dx + dy * dy + dz * dz;
      if (!(d2 < cut * cut)) continue;
      const double ux = p_.vx[i] - p_.vx[j], uy = p_.vy[i] - p_.vy[j], uz = p_.vz[i] - p_.vz[j];
      const double approach = dx * ux + dy * uy + dz * uz;
      if (!(approach < 0.0)) continue;
      // Closest distance of the straight relative path, squared; the margin
      // of a tenth of a skin covers the rounding of the two parabolas.
      const double closest2 = d2 - approach * approach / (ux * ux + uy * uy + uz * uz);
      const double touch = p_.radius[i] + p_.radius[j] + 0.1 * skin;
      if (closest2 < touch * touch) on_course[order[a]] = on_course[order[b]] = 1;
    }
  }
  std::vector<int>& keep = ballistic_keep_;
  keep.clear();
  bool joined = false;
  for (std::size_t a = 0; a < nb; ++a) {
    const int i = ballistic_[a];
    const Vec3 c = p_.position(i);
    const double ri = p_.radius[i];
    bool near = on_course[a] != 0;
    for (std::size_t w = 0; w < walls_.size() && !near; ++w) near = walls_[w].candidate_gap(c, ri, skin) < skin;
    if (!near && c.z - ri < top_at_build_ + 1.5 * skin) near = list_.any_within(p_, c, ri, skin, 0.5 * skin, in_list_.data());
    if (near) {
      state_[i] = static_cast<char>(GrainState::Awake);
      in_list_[i] = 1;
      joined = true;
    } else {
      keep.push_back(i);
    }
  }
  ballistic_.swap(keep);
  if (joined) need_rebuild_ = true;
}

void DemSystem::step() {
  if (settings_.choose_workers) {
    const double now = std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
    workers_ = worker_choice_.at_step(now, team_threads());
  }
  if (!forces_valid_) {
    // First evaluation (as LIGGGHTS' setup): forces without advancing history.
    if (need_rebuild_) rebuild_neighbors();
    compute_forces(false);
  }
  const Shortcuts& sc = settings_.shortcuts;
  const int n = static_cast<int>(p_.size());
  const double dt = choose_timestep();
  last_dt_ = dt;
  const double half = 0.5 * dt;
  const int nt = workers();  // the per-grain passes give the same results for any split
  const bool states = sc.sleeping || sc.ballistic;
  char* state = state_.data();
  constexpr char kAwake = kAwakeState, kWoken = kWokenState, kAsleep = kAsleepState;
  // Half kick and drift; the largest displacement since the last list build
  // is found in the same pass (it decides the rebuild).
  const double limit = 0.25 * settings_.skin * settings_.skin;
  const bool have_reference = !need_rebuild_ && x_at_build_.size() == p_.size();
  double moved = 0.0, spring_clock = 1e300;
  const auto owners = [&](int tid, int team, int& b, int& e) { owner_block(n, tid, team, b, e); };
  if (!states) {
    // Brute force: every grain awake; contiguous SIMD loops per thread block
    // (a free function with restrict parameters: a lambda's captured pointers
    // are reloaded after every store and the loop stays scalar).
    KickDriftArrays a{p_.x.data(), p_.y.data(), p_.z.data(), p_.vx.data(), p_.vy.data(), p_.vz.data(),
                      p_.wx.data(), p_.wy.data(), p_.wz.data(), p_.fx.data(), p_.fy.data(), p_.fz.data(),
                      p_.tx.data(), p_.ty.data(), p_.tz.data(), p_.inv_mass.data(), p_.inv_inertia.data(),
                      x_at_build_.data(), y_at_build_.data(), z_at_build_.data()};
#ifdef __AVX2__
    if (settings_.four_wide_contacts) {
      size_packed_rows();
      // The packed sums are started at the weight here (see compute_forces),
      // each grain by the thread that owns it in the force split.
      const DriftOutputs o{p_.radius.data(), p_.mass.data(), packed_xr_.data(), packed_vm_.data(), packed_w_.data(),
                           packed_f_.data(), packed_t_.data(), settings_.gravity};
      moved = parallel_blocks_max(n, nt, [&](int b, int e) { return kick_drift_pack(a, o, b, e, dt, have_reference); }, owners);
      rows_packed_ = true;
    } else
#endif
    moved = parallel_blocks_max(n, nt, [&](int b, int e) { return kick_drift(a, b, e, dt, have_reference); }, owners);
  } else {
    const bool clock = sc.ballistic && x_at_forget_.size() == p_.size();
    const DriftOutputs* pack = nullptr;
#ifdef __AVX2__
    // As brute force: the rows packed and f started at the weight here.
    DriftOutputs o{};
    if (settings_.four_wide_contacts) {
      size_packed_rows();
      o = DriftOutputs{p_.radius.data(), p_.mass.data(), packed_xr_.data(), packed_vm_.data(), packed_w_.data(),
                       packed_f_.data(), packed_t_.data(), settings_.gravity};
      pack = &o;
    }
#endif
    const auto m2 = parallel_blocks_max2(n, nt, [&](int b, int e) {
      return kick_drift_states_block(p_.x.data(), p_.y.data(), p_.z.data(), p_.vx.data(), p_.vy.data(), p_.vz.data(),
                                     p_.wx.data(), p_.wy.data(), p_.wz.data(), p_.fx.data(), p_.fy.data(),
                                     p_.fz.data(), p_.tx.data(), p_.ty.data(), p_.tz.data(), p_.inv_mass.data(),
                                     p_.inv_inertia.data(), x_at_build_.data(), y_at_build_.data(),
                                     z_at_build_.data(), clock ? x_at_forget_.data() : nullptr,
                                     y_at_forget_.data(), z_at_forget_.data(), state, b, e, dt, have_reference, pack);
    }, owners);
    moved = m2.first;
    spring_clock = m2.second;
#ifdef __AVX2__
    if (pack) rows_packed_ = true;
#endif
  }
  if (sc.ballistic) check_ballistic_joins();
  {
    // What the kick packed is for this step's force evaluation only, also
    // when the list build throws before it.
    struct ForgetPacked {
      DemSystem& s;
      ~ForgetPacked() { s.rows_packed_ = false; }
    } forget{*this};
    const bool moved_too_far = !(moved <= limit);  // NaN counts as moved
    const bool rebuild = need_rebuild_ || moved_too_far || !have_reference;
    if (sc.ballistic && !rebuild && !(spring_clock <= limit)) forget_separated_springs();
    if (rebuild) rebuild_neighbors();
    compute_forces(true);
  }
  if (!sc.sleeping && !sc.adaptive_timestep) {
    auto kick = [&](int b, int e) {
      kick_block(p_.vx.data(), p_.vy.data(), p_.vz.data(), p_.wx.data(), p_.wy.data(), p_.wz.data(), p_.fx.data(),
                 p_.fy.data(), p_.fz.data(), p_.tx.data(), p_.ty.data(), p_.tz.data(), p_.inv_mass.data(),
                 p_.inv_inertia.data(), b, e, half);
    };
    if (nt <= 1) {
      kick(0, n);
    } else {
#pragma omp parallel num_threads(nt)
      {
        int b, e;
        owner_block(n, omp_get_thread_num(), omp_get_num_threads(), b, e);
        kick(b, e);
      }
    }
  } else {
    // Second half kick, the sleep test and the largest speed in one pass.
    const double g = norm(settings_.gravity);
    const double vs2 = sc.sleep_speed * sc.sleep_speed, as = sc.sleep_acceleration * g;
    const auto [v2max, quiet_max] = parallel_blocks_max2(n, nt, [&](int b, int e) {
      return kick_sleep_test_block(p_.vx.data(), p_.vy.data(), p_.vz.data(), p_.wx.data(), p_.wy.data(), p_.wz.data(),
                                   p_.fx.data(), p_.fy.data(), p_.fz.data(), p_.tx.data(), p_.ty.data(), p_.tz.data(),
                                   p_.inv_mass.data(), p_.inv_inertia.data(), p_.mass.data(), p_.radius.data(),
                                   quiet_time_.data(), state, b, e, dt, sc.sleeping, vs2, as);
    }, owners);
    diag_.max_speed = std::sqrt(v2max);
    // Nothing to change when no wake was requested, no awake grain has been
    // quiet for the sleep time and no state changed since the last count (the
    // usual step while a pour goes on).
    const bool no_transition = sc.sleeping && asleep_count_epoch_ == sleep_epoch_ && quiet_max < sc.sleep_time &&
                               (n == 0 || std::memchr(wake_.data(), 1, static_cast<std::size_t>(n)) == nullptr);
    if (sc.sleeping && !no_transition) {
      std::size_t asleep = 0;
      for (int i = 0; i < n; ++i) {
        if (wake_[i]) {
          wake_[i] = 0;
          if (state[i] == kAsleep && p_.z[i] >= wake_floor_) {
            state[i] = kWoken; quiet_time_[i] = 0.0; ++diag_.wakes; ++sleep_epoch_;
          }
        } else if (state[i] == kAwake && quiet_time_[i] >= sc.sleep_time) {
          state[i] = kAsleep;
          p_.vx[i] = p_.vy[i] = p_.vz[i] = 0.0;
          p_.wx[i] = p_.wy[i] = p_.wz[i] = 0.0;
          ++diag_.sleeps; ++sleep_epoch_;
        }
        asleep += state[i] == kAsleep;
      }
      diag_.asleep = asleep;
      asleep_count_epoch_ = sleep_epoch_;
    }
  }
  diag_.ballistic = ballistic_.size();
  time_ += dt;
  ++steps_;
  // The first step sets the guard's reference (so even a short run is checked).
  if (settings_.energy_check_interval > 0 && (!energy_ref_valid_ || steps_ % settings_.energy_check_interval == 0)) check_energy();
}

double DemSystem::elastic_energy() const {
  double e = 0.0;
  const int rows = static_cast<int>(list_.offset.size()) - 1;
  for (int i = 0; i < rows; ++i)
    for (int k = list_.offset[i]; k < list_.offset[i + 1]; ++k) {
      const int j = list_.neighbor[k];
      const Vec3 d = p_.position(i) - p_.position(j);
      const double rsum = p_.radius[i] + p_.radius[j], r = norm(d);
      if (r >= rsum) continue;
      const double delta = rsum - r, r_eff = p_.radius[i] * p_.radius[j] / rsum;
      const PairCoefficients& pc = materials_.pair(p_.material[i], p_.material[j]);
      const double sq = std::sqrt(r_eff * delta);
      // Normal: integral of 4/3 E* sqrt(R* x) x dx; tangential: k_t xi^2 / 2.
      const double xi2 = list_.shear_x[k] * list_.shear_x[k] + list_.shear_y[k] * list_.shear_y[k] + list_.shear_z[k] * list_.shear_z[k];
      e += (8.0 / 15.0) * pc.effective_youngs * sq * delta * delta + 0.5 * 8.0 * pc.effective_shear * sq * xi2;
    }
  for (std::size_t w = 0; w < walls_.size(); ++w)
    for (int i : wall_candidates_[w]) {
      Vec3 n;
      const double gap = walls_[w].surface_gap(p_.position(i), p_.radius[i], n);
      if (gap >= 0.0) continue;
      const double delta = -gap, sq = std::sqrt(p_.radius[i] * delta);
      const PairCoefficients& pc = materials_.pair(p_.material[i], walls_[w].material);
      const Vec3& xi = wall_shear_[w][i];
      e += (8.0 / 15.0) * pc.effective_youngs * sq * delta * delta + 0.5 * 8.0 * pc.effective_shear * sq * dot(xi, xi);
    }
  return e;
}

void DemSystem::check_energy() {
  const double kinetic = kinetic_energy(), elastic = elastic_energy();
  const double e = kinetic + potential_energy() + elastic;
  if (!std::isfinite(e)) {
    check_finite();  // names the grain
    throw SimulationError("the energy is not finite at t = " + std::to_string(time_) + " s (blow-up)");
  }
  if (energy_ref_valid_) {
    // Floor: a millionth of the grains' weight times their radius (a bed at rest).
    double floor = 0.0;
    for (std::size_t i = 0; i < p_.size(); ++i) floor += 1e-6 * p_.mass[i] * norm(settings_.gravity) * p_.radius[i];
    const double rise = e - energy_ref_, allowed = settings_.energy_tolerance * energy_ref_scale_ + floor;
    if (rise > allowed) {
      std::ostringstream os;
      os.precision(3);
      os << "energy rose by " << rise << " J without a source between step " << energy_ref_step_ << " and step " << steps_
         << " (t = " << time_ << " s); the kinetic + elastic energy was " << energy_ref_scale_ << " J (tolerance "
         << settings_.energy_tolerance * 100.0 << "%). ";
      // Likely cause: the step against the Hertz bound of the fastest grain on the stiffest pair.
      double vmax = 0.0;
      for (std::size_t i = 0; i < p_.size(); ++i) vmax = std::max(vmax, norm(p_.velocity(i)));
      double bound = 1e300;
      for (std::size_t a = 0; a < p_.size() && vmax > 0; a += std::max<std::size_t>(1, p_.size() / 64)) {
        for (const Wall& w : walls_)
          bound = std::min(bound, kHertzFraction * hertz_contact_time(materials_.pair(p_.material[a], w.material).effective_youngs,
                                                                      p_.radius[a], p_.mass[a], vmax));
        bound = std::min(bound, kHertzFraction * hertz_contact_time(materials_.pair(p_.material[a], p_.material[a]).effective_youngs,
                                                                    0.5 * p_.radius[a], 0.5 * p_.mass[a], 2.0 * vmax));
      }
      if (bound < 1e300 && last_dt_ > bound)
        os << "Likely cause: dt " << last_dt_ << " s is above the Hertz bound " << bound << " s at the fastest grain's speed "
           << vmax << " m/s";
      else
        os << "Likely cause: a contact stiffer than the time step resolves (a step near the stability bound), or overlapping input";
      throw SimulationError(os.str());
    }
  }
  energy_ref_ = e;
  energy_ref_scale_ = kinetic + elastic;
  energy_ref_valid_ = true;
  energy_ref_step_ = steps_;
}

double DemSystem::kinetic_energy() const {
  double e = 0.0;
  for (std::size_t i = 0; i < p_.size(); ++i) {
    const Vec3 v = p_.velocity(i), w = p_.angular_velocity(i);
    e += 0.5 * p_.mass[i] * dot(v, v) + 0.5 * dot(w, w) / p_.inv_inertia[i];
  }
  return e;
}

double DemSystem::potential_energy() const {
  double e = 0.0;
  for (std::size_t i = 0; i < p_.size(); ++i) e -= p_.mass[i] * dot(settings_.gravity, p_.position(i));
  return e;
}

void DemSystem::check_finite() const {
  for (std::size_t i = 0; i < p_.size(); ++i) {
    const double s = p_.x[i] + p_.y[i] + p_.z[i] + p_.vx[i] + p_.vy[i] + p_.vz[i] + p_.wx[i] + p_.wy[i] + p_.wz[i];
    if (!std::isfinite(s)) {
      std::ostringstream os;
      os << "particle " << p_.id[i] << " has a non-finite state at t = " << time_ << " s, step " << steps_ << " (blow-up)";
      throw SimulationError(os.str());
    }
    if (has_domain_ && (p_.x[i] < domain_lo_.x || p_.y[i] < domain_lo_.y || p_.z[i] < domain_lo_.z || p_.x[i] > domain_hi_.x ||
                        p_.y[i] > domain_hi_.y || p_.z[i] > domain_hi_.z)) {
      std::ostringstream os;
      os << "grain " << p_.id[i] << " left the domain at (" << p_.x[i] << ", " << p_.y[i] << ", " << p_.z[i] << ") m, t = " << time_
         << " s, step " << steps_ << ", speed " << norm(p_.velocity(i))
         << " m/s; likely cause: it passed through a wall (the time step is too large for that speed, or the walls leave a gap)";
      throw SimulationError(os.str());
    }
  }
}

void DemSystem::save_state(StateArchive& a, const std::string& pre) const {
  for_each_grain_array(p_, [&](const char* name, const auto& v) { a.put(pre + "grains/" + name, v); });
  a.put_value(pre + "walls", static_cast<std::int64_t>(walls_.size()));
  for (std::size_t w = 0; w < walls_.size(); ++w) {
    const std::string q = pre + "wall_" + std::to_string(w) + "/";
    const WallTally& t = walls_[w].tally;
    a.put(q + "tally_force_torque", std::vector<Vec3>{t.force, t.torque});
    a.put_value(q + "tally_contacts", static_cast<std::int32_t>(t.contacts));
    a.put(q + "tally_bin_force", t.bin_force);
    a.put(q + "tally_bin_normal_force", t.bin_normal_force);
    a.put(q + "candidates", wall_candidates_[w]);
    a.put(q + "shear", wall_shear_[w]);
    a.put(q + "hits", wall_hits_[w]);
  }
  list_.save(a, pre + "neighbors/");
  visit_state_arrays(*this, [&](const char* name, const auto& v) { a.put(pre + name, v); });
  a.put(pre + "scalars",
        std::vector<double>{top_at_build_, hertz_coefficient_, omega2_max_, last_dt_, time_, settings_.skin, wake_floor_});
  a.put_value(pre + "steps", static_cast<std::int64_t>(steps_));
  a.put(pre + "flags", std::vector<char>{static_cast<char>(need_rebuild_), static_cast<char>(forces_valid_)});
  a.put_value(pre + "diagnostics", diag_);
}

void DemSystem::load_state(const StateArchive& a, const std::string& pre) {
  ++sleep_epoch_;
  for_each_grain_array(p_, [&](const char* name, auto& v) { a.get(pre + "grains/" + name, v); });
  const std::size_t n = p_.x.size();
  for_each_grain_array(p_, [&](const char* name, const auto& v) {
    if (v.size() != n) throw std::runtime_error(std::string("checkpoint: grain array '") + name + "' has the wrong length");
  });
  if (a.get_value<std::int64_t>(pre + "walls") != static_cast<std::int64_t>(walls_.size()))
    throw std::runtime_error("checkpoint: the scene has a different number of walls");
  for (std::size_t w = 0; w < walls_.size(); ++w) {
    const std::string q = pre + "wall_" + std::to_string(w) + "/";
    WallTally& t = walls_[w].tally;
    std::vector<Vec3> ft;
    a.get(q + "tally_force_torque", ft);
    if (ft.size() != 2) throw std::runtime_error("checkpoint: wall tally has the wrong shape");
    t.force = ft[0];
    t.torque = ft[1];
    t.contacts = a.get_value<std::int32_t>(q + "tally_contacts");
    a.get(q + "tally_bin_force", t.bin_force);
    a.get(q + "tally_bin_normal_force", t.bin_normal_force);
    a.get(q + "candidates", wall_candidates_[w]);
    a.get(q + "shear", wall_shear_[w]);
    a.get(q + "hits", wall_hits_[w]);
    if (wall_shear_[w].size() != n || wall_hits_[w].size() != wall_candidates_[w].size())
      throw std::runtime_error("checkpoint: wall contact history is inconsistent");
  }
  list_.load(a, pre + "neighbors/");
  split_.team = 0;  // made again from the loaded list
  note_one_material();
  visit_state_arrays(*this, [&](const char* name, auto& v) { a.get(pre + name, v); });
  if (state_.size() != n || wake_.size() != n || quiet_time_.size() != n || in_list_.size() != n)
    throw std::runtime_error("checkpoint: grain states are inconsistent");
  std::vector<double> sc;
  a.get(pre + "scalars", sc);
  if (sc.size() != 7) throw std::runtime_error("checkpoint: DEM scalars have the wrong shape");
  top_at_build_ = sc[0]; hertz_coefficient_ = sc[1]; omega2_max_ = sc[2]; last_dt_ = sc[3]; time_ = sc[4]; settings_.skin = sc[5];
  wake_floor_ = sc[6];
  steps_ = a.get_value<std::int64_t>(pre + "steps");
  std::vector<char> flags;
  a.get(pre + "flags", flags);
  if (flags.size() != 2) throw std::runtime_error("checkpoint: DEM flags have the wrong shape");
  need_rebuild_ = flags[0] != 0;
  forces_valid_ = flags[1] != 0;
  a.get_value(pre + "diagnostics", diag_);
}

}  // namespace sim
