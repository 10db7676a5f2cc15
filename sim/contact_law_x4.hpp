// The contact law of sim/contact_law.hpp four contacts at a time (AVX2), lane
// by lane the operations of hertz_history(), so its results are bit for bit.
#pragma once
#include "sim/contact_law.hpp"
#include "sim/material.hpp"
#include "sim/simd4.hpp"

namespace sim::detail {

#ifdef __AVX2__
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
  if (_mm256_movemask_pd(slip) == 0) {
    // No lane slips (most groups in a resting or slowly loaded bed): the
    // square root and the two divisions below would only feed slipping lanes.
    ftx = ftx - gamma_t * vtrx;
    fty = fty - gamma_t * vtry;
    ftz = ftz - gamma_t * vtrz;
  } else {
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

}  // namespace sim::detail
