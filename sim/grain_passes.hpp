// The per-grain passes of the integrator (half kicks, drift, the packing of
// the kernels' rows, the sleep test), as free functions over restrict
// arrays so that they vectorise: a lambda's captured pointers are reloaded
// after every store.
#pragma once
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <utility>

#include "sim/dem_system.hpp"
#include "sim/simd4.hpp"

namespace sim::detail {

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
inline double kick_drift_block(double* __restrict x, double* __restrict y, double* __restrict z, double* __restrict vx,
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

inline double kick_drift(const KickDriftArrays& a, int b, int e, double dt, bool have_reference) {
  return kick_drift_block(a.x, a.y, a.z, a.vx, a.vy, a.vz, a.wx, a.wy, a.wz, a.fx, a.fy, a.fz, a.tx, a.ty, a.tz, a.im,
                          a.ii, a.x0, a.y0, a.z0, b, e, dt, have_reference);
}

// Second half kick of grains [b, e) (brute force).
inline void kick_block(double* __restrict vx, double* __restrict vy, double* __restrict vz, double* __restrict wx,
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

// Four arrays a, b, c, d into rows a_i, b_i, c_i, d_i, kRecord doubles apart.
inline void pack_rows(const double* __restrict a, const double* __restrict b, const double* __restrict c,
               const double* __restrict d, double* __restrict out, int n) {
  int i = 0;
#ifdef __AVX2__
  for (; i + 4 <= n; i += 4) {
    const V4 cols[4] = {_mm256_loadu_pd(a + i), _mm256_loadu_pd(b + i), _mm256_loadu_pd(c + i), _mm256_loadu_pd(d + i)};
    V4 rows[4];
    transpose(cols, rows);
    for (int l = 0; l < 4; ++l) _mm256_store_pd(out + kRecord * (i + l), rows[l]);
  }
#endif
  for (; i < n; ++i) {
    double* o = out + kRecord * i;
    o[0] = a[i]; o[1] = b[i]; o[2] = c[i]; o[3] = d[i];
  }
}

// Rows (a_i, b_i, c_i, pad), kSumRecord doubles apart, of grains [b, e) back
// into the arrays a, b, c.
inline void unpack_rows(const double* __restrict rows, double* __restrict a, double* __restrict bb, double* __restrict c,
                 int b, int e) {
  int i = b;
#ifdef __AVX2__
  for (; i + 4 <= e; i += 4) {
    const V4 r[4] = {_mm256_loadu_pd(rows + kSumRecord * i), _mm256_loadu_pd(rows + kSumRecord * (i + 1)),
                     _mm256_loadu_pd(rows + kSumRecord * (i + 2)), _mm256_loadu_pd(rows + kSumRecord * (i + 3))};
    V4 cols[4];
    transpose(r, cols);
    _mm256_storeu_pd(a + i, cols[0]); _mm256_storeu_pd(bb + i, cols[1]); _mm256_storeu_pd(c + i, cols[2]);
  }
#endif
  for (; i < e; ++i) {
    const double* r = rows + kSumRecord * i;
    a[i] = r[0]; bb[i] = r[1]; c[i] = r[2];
  }
}

// Grain i's packed sums (see DemSystem::packed_sums_) started at its weight m g,
// with zero torque.
inline void start_packed_sums(double* f4, double* t4, std::size_t i, double m, const Vec3& g) {
  const double weight[4] = {m * g.x, m * g.y, m * g.z, 0.0};
  std::memcpy(f4 + kSumRecord * i, weight, sizeof weight);
  for (int c = 0; c < 4; ++c) t4[kSumRecord * i + c] = 0.0;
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
    for (int l = 0; l < 4; ++l) _mm256_store_pd(out[q] + kRecord * (i + l), rows[l]);
  }
  const V4 zero = _mm256_setzero_pd();
  const V4 weight[4] = {_mm256_mul_pd(mass, g4[0]), _mm256_mul_pd(mass, g4[1]), _mm256_mul_pd(mass, g4[2]), zero};
  V4 rows[4];
  transpose(weight, rows);
  for (int l = 0; l < 4; ++l) {
    _mm256_storeu_pd(o.f4 + kSumRecord * (i + l), rows[l]);
    _mm256_storeu_pd(o.t4 + kSumRecord * (i + l), zero);
  }
}

// pack_four for one grain.
[[gnu::always_inline]] inline void pack_one(const DriftOutputs& o, int i, double x, double y, double z, double vx,
                                            double vy, double vz, double wx, double wy, double wz, double inv_mass) {
  const double rows[3][4] = {{x, y, z, o.radius[i]}, {vx, vy, vz, o.mass[i]}, {wx, wy, wz, inv_mass}};
  std::memcpy(o.xr + kRecord * i, rows[0], sizeof rows[0]);
  std::memcpy(o.vm + kRecord * i, rows[1], sizeof rows[1]);
  std::memcpy(o.w + kRecord * i, rows[2], sizeof rows[2]);
  start_packed_sums(o.f4, o.t4, static_cast<std::size_t>(i), o.mass[i], o.gravity);
}

// kick_drift() that also writes the wide kernels' packed rows and starts
// the packed sums at the weight: the grain is in
// registers here, so the contact pass need not read all of its arrays again.
// The kick and drift are kick_drift_block's operations (one FMA each), so the
// result is bit for bit the same.
inline double kick_drift_pack(const KickDriftArrays& a, const DriftOutputs& o, int b, int e, double dt, bool have_reference) {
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

// The largest squared displacement from (x0, y0, z0) of grains [b, e) whose
// state is `code` (counted) or is not `code` (!counted); NaN if one is NaN.
inline double largest_state_displacement(const double* x, const double* y, const double* z, const double* x0,
                                         const double* y0, const double* z0, const char* state, int b, int e,
                                         char code, bool counted) {
  double m = 0.0;
  bool nan = false;
  for (int i = b; i < e; ++i) {
    const double dx = x[i] - x0[i], dy = y[i] - y0[i], dz = z[i] - z0[i];
    const double r2 = dx * dx + dy * dy + dz * dz;
    const double d2 = (state[i] == code) == counted ? r2 : 0.0;
    m = m > d2 ? m : d2;
    nan |= d2 != d2;
  }
  return nan ? std::numeric_limits<double>::quiet_NaN() : m;
}

#ifdef __AVX2__
// The squared distances of four grains from (x0, y0, z0), 0 outside `mask`
// (the sum of squares contracts to the scalar loops' FMAs).
inline V4 masked_distance2(V4 mask, V4 x, V4 y, V4 z, const double* x0, const double* y0, const double* z0) {
  const V4 dx = _mm256_sub_pd(x, _mm256_loadu_pd(x0)), dy = _mm256_sub_pd(y, _mm256_loadu_pd(y0)),
           dz = _mm256_sub_pd(z, _mm256_loadu_pd(z0));
  return _mm256_and_pd(mask, _mm256_fmadd_pd(dz, dz, _mm256_fmadd_pd(dy, dy, _mm256_mul_pd(dx, dx))));
}

// The larger of `start` and the largest of four lanes.
inline double largest_lane(V4 v, double start) {
  alignas(32) double l4[4];
  _mm256_store_pd(l4, v);
  for (int l = 0; l < 4; ++l) start = start > l4[l] ? start : l4[l];
  return start;
}
#endif

// Half kick and drift of grains [b, e) with grain states (sleeping or
// ballistic on). An awake grain moves and spins; a ballistic grain flies
// (outside the list, so it decides no rebuild); a sleeping grain stays put and
// a grain woken last step starts from rest with the full force of this step
// (its last force missed its frozen pairs). Both of those are at rest (v = w =
// 0), so masking their kick leaves them bit for bit where they were. Returns
// the largest squared displacement of an awake grain since the list build and,
// with x1 (the positions at the last spring forget), of a grain not asleep
// since then (the springs' clock, see DemSystem::forget_separated_springs).
// With o (AVX2), it also writes the wide kernels' packed rows and starts
// the packed sums at the weight, as kick_drift_pack does.
inline std::pair<double, double> kick_drift_states_block(double* __restrict x, double* __restrict y, double* __restrict z, double* __restrict vx,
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
  // The displacements since the build and the forget, in the same pass (a
  // maximum does not depend on the order).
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
      const V4 d2 = masked_distance2(awake, nx, ny, nz, x0 + i, y0 + i, z0 + i);
      mv4 = _mm256_max_pd(mv4, d2);
      bad4 = _mm256_or_pd(bad4, _mm256_cmp_pd(d2, d2, _CMP_UNORD_Q));
    }
    if (x1)
      clock4 = _mm256_max_pd(clock4, masked_distance2(_mm256_andnot_pd(lanes_equal(st, kAsleepState), all), nx, ny, nz,
                                                      x1 + i, y1 + i, z1 + i));
  }
  mv = largest_lane(mv4, mv);
  if (x1) clock = largest_lane(clock4, clock);
  bad = _mm256_movemask_pd(bad4) != 0;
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
    const double tail = largest_state_displacement(x, y, z, x0, y0, z0, state, vector_end, e, kAwakeState, true);
    mv = mv > tail ? mv : tail;
    bad |= tail != tail;
  }
  if (x1) {
    const double tail = largest_state_displacement(x, y, z, x1, y1, z1, state, vector_end, e, kAsleepState, false);
    clock = clock > tail ? clock : tail;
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
[[gnu::noinline]] inline std::pair<double, double> kick_sleep_test_block(double* __restrict vx, double* __restrict vy, double* __restrict vz,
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

}  // namespace sim::detail
