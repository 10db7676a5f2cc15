// See wide_law.hpp. This file is compiled once per x86 level by Highway's
// foreach_target (it includes itself); the kernel below is written once, in
// Highway's portable operations.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "sim/wide_law.cpp"
#include "hwy/foreach_target.h"  // IWYU pragma: keep
#include "hwy/highway.h"
#include "sim/packed_rows.hpp"
#include "sim/wide_law.hpp"

HWY_BEFORE_NAMESPACE();
namespace sim::detail::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

#if HWY_ARCH_X86 && HWY_TARGET <= HWY_AVX2
using D = hn::ScalableTag<double>;
using V = hn::Vec<D>;
constexpr int kLanes = static_cast<int>(hn::MaxLanes(D()));
static_assert(kLanes == 4 || kLanes == 8, "rows of four doubles: one vector (AVX2) or two (AVX-512)");
using D4 = hn::Full256<double>;  // one packed row

// The vectors A_m hold rows m (and m + 4 with eight lanes); within each
// 256-bit half this is the four-wide transpose (unpack, then swap and blend
// 128-bit blocks), so column f holds field f of the lanes in order. The
// transpose is its own inverse: from columns it gives rows.
HWY_INLINE void transpose(D d, V a0, V a1, V a2, V a3, V& c0, V& c1, V& c2, V& c3) {
  const V t0 = hn::InterleaveLower(d, a0, a1), t1 = hn::InterleaveUpper(d, a0, a1);
  const V t2 = hn::InterleaveLower(d, a2, a3), t3 = hn::InterleaveUpper(d, a2, a3);
  c0 = hn::OddEvenBlocks(hn::SwapAdjacentBlocks(t2), t0);
  c1 = hn::OddEvenBlocks(hn::SwapAdjacentBlocks(t3), t1);
  c2 = hn::OddEvenBlocks(t2, hn::SwapAdjacentBlocks(t0));
  c3 = hn::OddEvenBlocks(t3, hn::SwapAdjacentBlocks(t1));
}

template <class DD>  // a template, so that the other width's branch is discarded
HWY_INLINE hn::Vec<DD> row_pair(DD d, const double* packed, int lo, int hi) {
  if constexpr (hn::MaxLanes(DD()) == 8) {
    const D4 d4;
    return hn::Combine(d, hn::Load(d4, packed + kRecord * hi), hn::Load(d4, packed + kRecord * lo));
  } else {
    (void)hi;
    return hn::Load(d, packed + kRecord * lo);
  }
}

// Field columns of the lanes' grains idx[0..kLanes) from packed rows.
HWY_INLINE void load_columns(D d, const double* packed, const int* idx, V& c0, V& c1, V& c2, V& c3) {
  constexpr int h = kLanes / 2;  // with four lanes, hi is unused
  transpose(d, row_pair(d, packed, idx[0], idx[h % kLanes]), row_pair(d, packed, idx[1], idx[(1 + h) % kLanes]),
            row_pair(d, packed, idx[2], idx[(2 + h) % kLanes]), row_pair(d, packed, idx[3], idx[(3 + h) % kLanes]),
            c0, c1, c2, c3);
}

// Lane l's row (x, y, z, 0) of the transposed columns r[0..3].
template <class VV>
HWY_INLINE hn::Vec<D4> lane_row(const VV r[4], int l) {
  if constexpr (sizeof(VV) == 64) {
    const D4 d4;
    return l < 4 ? hn::LowerHalf(d4, r[l]) : hn::UpperHalf(d4, r[l - 4]);
  } else {
    return r[l];
  }
}

// The pair coefficients of each lane.
struct LaneCoefficients {
  V youngs, shear_mod, friction, beta, s2e, s8g, stiffness;
};

template <ContactLaw Law>
HWY_INLINE LaneCoefficients coefficients(D d, const WideContacts& a, const int* ii, const int* jj) {
  auto pick = [](const PairCoefficients& p) { return Law == ContactLaw::Liggghts ? p.beta : p.beta_clipped; };
  if (a.one_kind) {
    const PairCoefficients& p = *a.one_kind;
    return {hn::Set(d, p.effective_youngs), hn::Set(d, p.effective_shear), hn::Set(d, p.friction),
            hn::Set(d, pick(p)), hn::Set(d, p.sqrt_two_youngs), hn::Set(d, p.sqrt_eight_shear),
            hn::Set(d, p.step_stiffness)};
  }
  HWY_ALIGN double f[7][kLanes];
  for (int l = 0; l < kLanes; ++l) {
    const PairCoefficients& p = a.table[a.mat[ii[l]] * a.stride + a.mat[jj[l]]];
    f[0][l] = p.effective_youngs; f[1][l] = p.effective_shear; f[2][l] = p.friction; f[3][l] = pick(p);
    f[4][l] = p.sqrt_two_youngs; f[5][l] = p.sqrt_eight_shear; f[6][l] = p.step_stiffness;
  }
  return {hn::Load(d, f[0]), hn::Load(d, f[1]), hn::Load(d, f[2]), hn::Load(d, f[3]),
          hn::Load(d, f[4]), hn::Load(d, f[5]), hn::Load(d, f[6])};
}

template <ContactLaw Law, bool Track>
WideLawMaxima contacts(double dt, bool update_history, const WideContacts& a, int* ck, int n) {
  const D d;
  const V zero = hn::Zero(d), one = hn::Set(d, 1.0), half = hn::Set(d, 0.5), vdt = hn::Set(d, dt);
  V ratio_max = zero, omega2_max = zero;
  for (int l = 1; l < kLanes && n > 0; ++l) ck[n - 1 + l] = ck[n - 1];
  for (int c = 0; c < n; c += kLanes) {
    int kk[kLanes], ii[kLanes], jj[kLanes];
    HWY_ALIGN double springs[3][kLanes];
    for (int l = 0; l < kLanes; ++l) {
      const int k = ck[c + l];
      kk[l] = k; ii[l] = a.row[k]; jj[l] = a.nb[k];
      springs[0][l] = a.sx[k]; springs[1][l] = a.sy[k]; springs[2][l] = a.sz[k];
    }
    V xi, yi, zi, ri, xj, yj, zj, rj, vxi, vyi, vzi, mi, vxj, vyj, vzj, mj, wxi, wyi, wzi, imi, wxj, wyj, wzj, imj;
    load_columns(d, a.xr, ii, xi, yi, zi, ri); load_columns(d, a.xr, jj, xj, yj, zj, rj);
    load_columns(d, a.vm, ii, vxi, vyi, vzi, mi); load_columns(d, a.vm, jj, vxj, vyj, vzj, mj);
    load_columns(d, a.wq, ii, wxi, wyi, wzi, imi); load_columns(d, a.wq, jj, wxj, wyj, wzj, imj);
    // The geometry (hertz_history_x4's operations, in its order).
    const V dx = xi - xj, dy = yi - yj, dz = zi - zj;
    const V rsum = ri + rj;
    const V r = hn::Sqrt(dx * dx + dy * dy + dz * dz);
    const V overlap = rsum - r;
    ratio_max = hn::Max(ratio_max, overlap / hn::Min(ri, rj));
    const V ir = one / r;
    const V nx = dx * ir, ny = dy * ir, nz = dz * ir;
    const V vrx = vxi - vxj, vry = vyi - vyj, vrz = vzi - vzj;
    const V li = ri - half * overlap, lj = rj - half * overlap;
    const V lx = li * wxi + lj * wxj, ly = li * wyi + lj * wyj, lz = li * wzi + lj * wzj;
    const V msum = mi + mj;
    const V inv = one / (rsum * msum);
    const V r_eff = ri * rj * msum * inv;
    const V m_eff = mi * mj * rsum * inv;
    V sx = hn::Load(d, springs[0]), sy = hn::Load(d, springs[1]), sz = hn::Load(d, springs[2]);
    // The law (hertz_law_x4's operations, in its order).
    const LaneCoefficients pc = coefficients<Law>(d, a, ii, jj);
    const V sqrt_rd = hn::Sqrt(r_eff * overlap);
    const V kn = hn::Set(d, 4.0 / 3.0) * pc.youngs * sqrt_rd;
    const V kt = hn::Set(d, 8.0) * pc.shear_mod * sqrt_rd;
    const V root = hn::Set(d, -2.0 * kSqrtFiveSixths) * pc.beta * hn::Sqrt(sqrt_rd * m_eff);
    const V gamma_n = root * pc.s2e;
    const V gamma_t = root * pc.s8g;
    const V vn = vrx * nx + vry * ny + vrz * nz;
    V fn = kn * overlap - gamma_n * vn;
    if constexpr (Law == ContactLaw::Corrected) fn = hn::IfThenElse(fn < zero, zero, fn);
    const V vtx = vrx - vn * nx, vty = vry - vn * ny, vtz = vrz - vn * nz;
    const V vtrx = vtx + (ny * lz - nz * ly), vtry = vty + (nz * lx - nx * lz), vtrz = vtz + (nx * ly - ny * lx);
    if (update_history) {
      if constexpr (Law == ContactLaw::Liggghts) {
        sx = sx + vtrx * vdt; sy = sy + vtry * vdt; sz = sz + vtrz * vdt;
        const V rsht = sx * nx + sy * ny + sz * nz;
        sx = sx - rsht * nx; sy = sy - rsht * ny; sz = sz - rsht * nz;
      } else {
        const V mag2 = sx * sx + sy * sy + sz * sz;
        const V rsht = sx * nx + sy * ny + sz * nz;
        sx = sx - rsht * nx; sy = sy - rsht * ny; sz = sz - rsht * nz;
        const V proj2 = sx * sx + sy * sy + sz * sz;
        const auto some = proj2 > zero;
        const V keep = hn::Sqrt(mag2 / hn::IfThenElse(some, proj2, one));
        sx = hn::IfThenElse(some, sx * keep, sx); sy = hn::IfThenElse(some, sy * keep, sy);
        sz = hn::IfThenElse(some, sz * keep, sz);
        sx = sx + vtrx * vdt; sy = sy + vtry * vdt; sz = sz + vtrz * vdt;
      }
    }
    const V nkt = hn::Neg(kt);
    V ftx = sx * nkt, fty = sy * nkt, ftz = sz * nkt;
    const V spring2 = kt * kt * (sx * sx + sy * sy + sz * sz);
    const V cap = Law == ContactLaw::Liggghts ? pc.friction * hn::Abs(fn) : pc.friction * fn;
    const auto slip = spring2 > cap * cap;
    // Slip: the spring cut back to the cap, no damping (and the history with it).
    const V cut = cap / hn::Sqrt(hn::IfThenElse(slip, spring2, one));
    const V cx = ftx * cut, cy = fty * cut, cz = ftz * cut;
    ftx = hn::IfThenElse(slip, cx, ftx - gamma_t * vtrx);
    fty = hn::IfThenElse(slip, cy, fty - gamma_t * vtry);
    ftz = hn::IfThenElse(slip, cz, ftz - gamma_t * vtrz);
    if (update_history) {
      const V back = hn::Set(d, -1.0) / kt;
      sx = hn::IfThenElse(slip, ftx * back, sx); sy = hn::IfThenElse(slip, fty * back, sy);
      sz = hn::IfThenElse(slip, ftz * back, sz);
    }
    if constexpr (Law == ContactLaw::Corrected) {
      // Sticking: spring + damping capped as well.
      const V ft2 = ftx * ftx + fty * fty + ftz * ftz;
      const auto over = hn::AndNot(slip, ft2 > cap * cap);
      const V scale = cap / hn::Sqrt(hn::IfThenElse(over, ft2, one));
      ftx = hn::IfThenElse(over, ftx * scale, ftx); fty = hn::IfThenElse(over, fty * scale, fty);
      ftz = hn::IfThenElse(over, ftz * scale, ftz);
    }
    const V fx = fn * nx + ftx, fy = fn * ny + fty, fz = fn * nz + ftz;
    const V qx = ny * ftz - nz * fty, qy = nz * ftx - nx * ftz, qz = nx * fty - ny * ftx;
    // Out, contact by contact in the list's order (the order of every sum).
    const int lanes = n - c < kLanes ? n - c : kLanes;
    hn::Store(sx, d, springs[0]); hn::Store(sy, d, springs[1]); hn::Store(sz, d, springs[2]);
    for (int l = 0; l < lanes; ++l) {
      a.sx[kk[l]] = springs[0][l]; a.sy[kk[l]] = springs[1][l]; a.sz[kk[l]] = springs[2][l];
    }
    if constexpr (Track) {
      // 1/m* = 1/m_i + 1/m_j (the w rows carry 1/m in their fourth lane);
      // spare lanes repeat a real contact, so they change no maximum.
      omega2_max = hn::Max(omega2_max, pc.stiffness * sqrt_rd * (imi + imj));
      if (a.nref) {
        HWY_ALIGN double fr[kLanes];
        hn::Store(fx * nx + fy * ny + fz * nz, d, fr);
        for (int l = 0; l < lanes; ++l) a.nref[kk[l]] = fr[l];
      }
    }
    HWY_ALIGN double lever[2][kLanes];
    hn::Store(li, d, lever[0]); hn::Store(lj, d, lever[1]);
    if (a.f4) {
      // Into the packed sums: a lane's force and n x F_t as rows (x, y, z, 0),
      // one add per grain (n x F_t times the lever arm fused, as the
      // four-wide law does).
      V fr[4], qr[4];
      transpose(d, fx, fy, fz, zero, fr[0], fr[1], fr[2], fr[3]);
      transpose(d, qx, qy, qz, zero, qr[0], qr[1], qr[2], qr[3]);
      const D4 d4;
      for (int l = 0; l < lanes; ++l) {
        double *fi = a.f4 + kSumRecord * ii[l], *fj = a.f4 + kSumRecord * jj[l], *ti = a.t4 + kSumRecord * ii[l],
               *tj = a.t4 + kSumRecord * jj[l];
        const auto f = lane_row(fr, l), q = lane_row(qr, l);
        hn::StoreU(hn::LoadU(d4, fi) + f, d4, fi);
        hn::StoreU(hn::LoadU(d4, fj) - f, d4, fj);
        hn::StoreU(hn::NegMulAdd(hn::Set(d4, lever[0][l]), q, hn::LoadU(d4, ti)), d4, ti);
        hn::StoreU(hn::NegMulAdd(hn::Set(d4, lever[1][l]), q, hn::LoadU(d4, tj)), d4, tj);
      }
    } else {
      HWY_ALIGN double o[6][kLanes];
      hn::Store(fx, d, o[0]); hn::Store(fy, d, o[1]); hn::Store(fz, d, o[2]);
      hn::Store(qx, d, o[3]); hn::Store(qy, d, o[4]); hn::Store(qz, d, o[5]);
      for (int l = 0; l < lanes; ++l) {
        const int i = ii[l], j = jj[l];
        a.fx[i] += o[0][l]; a.fy[i] += o[1][l]; a.fz[i] += o[2][l];
        a.fx[j] -= o[0][l]; a.fy[j] -= o[1][l]; a.fz[j] -= o[2][l];
        const double cli = lever[0][l], clj = lever[1][l];
        a.tx[i] -= cli * o[3][l]; a.ty[i] -= cli * o[4][l]; a.tz[i] -= cli * o[5][l];
        a.tx[j] -= clj * o[3][l]; a.ty[j] -= clj * o[4][l]; a.tz[j] -= clj * o[5][l];
      }
    }
  }
  return {hn::GetLane(hn::MaxOfLanes(d, ratio_max)), hn::GetLane(hn::MaxOfLanes(d, omega2_max))};
}

WideLawMaxima WideLaw(int law, bool track, double dt, bool update_history, const WideContacts& a, int* ck, int n) {
  if (law == static_cast<int>(ContactLaw::Liggghts))
    return track ? contacts<ContactLaw::Liggghts, true>(dt, update_history, a, ck, n)
                 : contacts<ContactLaw::Liggghts, false>(dt, update_history, a, ck, n);
  return track ? contacts<ContactLaw::Corrected, true>(dt, update_history, a, ck, n)
               : contacts<ContactLaw::Corrected, false>(dt, update_history, a, ck, n);
}

int WideLawLanes() { return kLanes; }
#else
// Narrower than a packed row: the pair kernel's own loops do the work.
WideLawMaxima WideLaw(int, bool, double, bool, const WideContacts&, int*, int) { return {-1.0, 0.0}; }
int WideLawLanes() { return 0; }
#endif
const char* WideLawTarget() { return hwy::TargetName(HWY_TARGET); }

}  // namespace sim::detail::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace sim::detail {

HWY_EXPORT(WideLaw);
HWY_EXPORT(WideLawLanes);
HWY_EXPORT(WideLawTarget);

WideLawMaxima wide_law(ContactLaw law, bool track, double dt, bool update_history, const WideContacts& a, int* ck,
                       int n) {
  return HWY_DYNAMIC_DISPATCH(WideLaw)(static_cast<int>(law), track, dt, update_history, a, ck, n);
}

int wide_law_lanes() {
  static const int lanes = HWY_DYNAMIC_DISPATCH(WideLawLanes)();
  return lanes;
}

const char* wide_law_target() { return HWY_DYNAMIC_DISPATCH(WideLawTarget)(); }

}  // namespace sim::detail
#endif
