// See wide_law.hpp. This file is compiled once per x86 level by Highway's
// foreach_target (it includes itself); the kernel below is written once, in
// Highway's portable operations.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "sim/wide_law.cpp"
#include "hwy/foreach_target.h"  // IWYU pragma: keep
#include <algorithm>

#include "hwy/highway.h"
#include "sim/packed_rows.hpp"
#include "sim/wide_law.hpp"

HWY_BEFORE_NAMESPACE();
namespace sim::detail::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// The contact law, compiled for this target (see contact_law_body.hpp). Its
// calls name this copy (`here::`), since argument-dependent lookup would find
// namespace sim's as well.
#include "sim/contact_law_body.hpp"
namespace here = ::sim::detail::HWY_NAMESPACE;

#if HWY_ARCH_X86 && HWY_TARGET <= HWY_AVX2
using D = hn::ScalableTag<double>;
using V = hn::Vec<D>;
constexpr int kLanes = static_cast<int>(hn::MaxLanes(D()));
static_assert(kLanes == 4 || kLanes == 8, "rows of four doubles: one vector (AVX2) or two (AVX-512)");
using D4 = hn::Full256<double>;  // one packed row

// The vectors A_m hold rows m (and m + 4 with eight lanes); within each
// 256-bit half this is the 4x4 transpose (unpack, then swap and blend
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

// The contact law's lane operations in Highway's (contact_law.hpp).
struct Lanes {
  using V = hn::Vec<D>;
  using M = hn::Mask<D>;
  static V set(double a) { return hn::Set(D(), a); }
  static V sqrt(V a) { return hn::Sqrt(a); }
  static V abs(V a) { return hn::Abs(a); }
  static V neg(V a) { return hn::Neg(a); }
  static V min(V a, V b) { return hn::Min(a, b); }
  static V select(M m, V a, V b) { return hn::IfThenElse(m, a, b); }
  static M less(V a, V b) { return a < b; }
  static M greater(V a, V b) { return a > b; }
  static M and_not(M a, M b) { return hn::AndNot(a, b); }
  static bool any(M m) { return !hn::AllFalse(D(), m); }
};

// The pair coefficients of each lane (pick(l): lane l's), and the
// adaptive step's stiffness.
template <ContactLaw Law, class Pick>
HWY_INLINE LawCoefficients<Lanes> coefficients(D d, const PairCoefficients* one_kind, Pick pick, V& stiffness) {
  if (one_kind) {
    stiffness = hn::Set(d, one_kind->step_stiffness);
    return here::law_coefficients<Law, Lanes>(*one_kind);
  }
  HWY_ALIGN double f[7][kLanes];
  for (int l = 0; l < kLanes; ++l) {
    const PairCoefficients& p = pick(l);
    f[0][l] = p.effective_youngs; f[1][l] = p.effective_shear; f[2][l] = p.friction;
    f[3][l] = LawRules<Law>::beta(p); f[4][l] = p.sqrt_two_youngs; f[5][l] = p.sqrt_eight_shear;
    f[6][l] = p.step_stiffness;
  }
  stiffness = hn::Load(d, f[6]);
  return {hn::Load(d, f[0]), hn::Load(d, f[1]), hn::Load(d, f[2]),
          hn::Load(d, f[3]), hn::Load(d, f[4]), hn::Load(d, f[5])};
}

// The lanes' grains idx[0..kLanes) from their packed rows.
HWY_INLINE GrainLanes<Lanes> grains(D d, const double* xr, const double* vm, const double* wq, const int* idx) {
  GrainLanes<Lanes> g;
  load_columns(d, xr, idx, g.x, g.y, g.z, g.r);
  load_columns(d, vm, idx, g.vx, g.vy, g.vz, g.m);
  load_columns(d, wq, idx, g.wx, g.wy, g.wz, g.inv_m);
  return g;
}

template <ContactLaw Law, bool Track>
WideLawMaxima contacts(double dt, bool update_history, const WideContacts& a, int* ck, int n) {
  const D d;
  const V zero = hn::Zero(d), vdt = hn::Set(d, dt);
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
    const GrainLanes<Lanes> gi = grains(d, a.xr, a.vm, a.wq, ii), gj = grains(d, a.xr, a.vm, a.wq, jj);
    const PairGeometry<Lanes> g = here::pair_geometry(gi, gj);
    ratio_max = hn::Max(ratio_max, g.ratio);
    V sx = hn::Load(d, springs[0]), sy = hn::Load(d, springs[1]), sz = hn::Load(d, springs[2]);
    V stiffness;
    const LawCoefficients<Lanes> pc = coefficients<Law>(
        d, a.one_kind, [&](int l) -> const PairCoefficients& { return a.table[a.mat[ii[l]] * a.stride + a.mat[jj[l]]]; },
        stiffness);
    const LawOutput<Lanes> o = here::hertz_law<Law, Lanes>(pc, g.in, vdt, sx, sy, sz, update_history);
    const V nx = g.in.nx, ny = g.in.ny, nz = g.in.nz, li = g.li, lj = g.lj;
    const V fx = o.fx, fy = o.fy, fz = o.fz;
    const V qx = ny * o.tz - nz * o.ty, qy = nz * o.tx - nx * o.tz, qz = nx * o.ty - ny * o.tx;  // n x F_t
    // Out, contact by contact in the list's order (the order of every sum).
    const int lanes = n - c < kLanes ? n - c : kLanes;
    hn::Store(sx, d, springs[0]); hn::Store(sy, d, springs[1]); hn::Store(sz, d, springs[2]);
    for (int l = 0; l < lanes; ++l) {
      a.sx[kk[l]] = springs[0][l]; a.sy[kk[l]] = springs[1][l]; a.sz[kk[l]] = springs[2][l];
    }
    if constexpr (Track) {
      // 1/m* = 1/m_i + 1/m_j (the w rows carry 1/m in their fourth lane);
      // spare lanes repeat a real contact, so they change no maximum.
      omega2_max = hn::Max(omega2_max, stiffness * o.sqrt_rd * (gi.inv_m + gj.inv_m));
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
      // one add per grain (n x F_t times the lever arm fused).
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

// The touching contacts of one wall, kLanes at a time: per contact the
// grain's rows, the normal and overlap the caller found, the wall's velocity.
template <ContactLaw Law, bool Track>
double wall_contacts(double dt, bool update_history, const WideWallContacts& a, int n) {
  const D d;
  const V zero = hn::Zero(d), half = hn::Set(d, 0.5), vdt = hn::Set(d, dt);
  const V wvx = hn::Set(d, a.wall_velocity.x), wvy = hn::Set(d, a.wall_velocity.y), wvz = hn::Set(d, a.wall_velocity.z);
  V omega2_max = zero;
  for (int c = 0; c < n; c += kLanes) {
    int ii[kLanes];
    HWY_ALIGN double in[7][kLanes];  // nx, ny, nz, overlap, and the spring
    for (int l = 0; l < kLanes; ++l) {
      const int q = std::min(c + l, n - 1);  // spare lanes repeat the last contact
      ii[l] = a.grain[q];
      in[0][l] = a.nx[q]; in[1][l] = a.ny[q]; in[2][l] = a.nz[q]; in[3][l] = a.overlap[q];
      const Vec3& sp = a.shear[ii[l]];
      in[4][l] = sp.x; in[5][l] = sp.y; in[6][l] = sp.z;
    }
    const GrainLanes<Lanes> g = grains(d, a.xr, a.vm, a.wq, ii);
    LawInput<Lanes> st;
    st.nx = hn::Load(d, in[0]); st.ny = hn::Load(d, in[1]); st.nz = hn::Load(d, in[2]);
    st.overlap = hn::Load(d, in[3]);
    st.vrx = g.vx - wvx; st.vry = g.vy - wvy; st.vrz = g.vz - wvz;
    const V ci = g.r - half * st.overlap;
    st.lx = g.wx * ci; st.ly = g.wy * ci; st.lz = g.wz * ci;
    st.r_eff = g.r; st.m_eff = g.m;
    V sx = hn::Load(d, in[4]), sy = hn::Load(d, in[5]), sz = hn::Load(d, in[6]);
    V stiffness;
    const LawCoefficients<Lanes> pc = coefficients<Law>(
        d, a.one_kind, [&](int l) -> const PairCoefficients& { return a.table[a.mat[ii[l]] * a.stride + a.wall_material]; },
        stiffness);
    const LawOutput<Lanes> o = here::hertz_law<Law, Lanes>(pc, st, vdt, sx, sy, sz, update_history);
    if constexpr (Track) omega2_max = hn::Max(omega2_max, stiffness * o.sqrt_rd / g.m);
    const V qx = st.ny * o.tz - st.nz * o.ty, qy = st.nz * o.tx - st.nx * o.tz, qz = st.nx * o.ty - st.ny * o.tx;
    HWY_ALIGN double out[9][kLanes];
    hn::Store(o.fx, d, out[0]); hn::Store(o.fy, d, out[1]); hn::Store(o.fz, d, out[2]);
    hn::Store(qx, d, out[3]); hn::Store(qy, d, out[4]); hn::Store(qz, d, out[5]);
    hn::Store(sx, d, out[6]); hn::Store(sy, d, out[7]); hn::Store(sz, d, out[8]);
    const int lanes = n - c < kLanes ? n - c : kLanes;
    for (int l = 0; l < lanes; ++l) {
      const int q = c + l;
      a.fx[q] = out[0][l]; a.fy[q] = out[1][l]; a.fz[q] = out[2][l];
      a.qx[q] = out[3][l]; a.qy[q] = out[4][l]; a.qz[q] = out[5][l];
      a.shear[ii[l]] = Vec3{out[6][l], out[7][l], out[8][l]};
    }
  }
  return hn::GetLane(hn::MaxOfLanes(d, omega2_max));
}

double WideWallLaw(int law, bool track, double dt, bool update_history, const WideWallContacts& a, int n) {
  if (law == static_cast<int>(ContactLaw::Liggghts))
    return track ? wall_contacts<ContactLaw::Liggghts, true>(dt, update_history, a, n)
                 : wall_contacts<ContactLaw::Liggghts, false>(dt, update_history, a, n);
  return track ? wall_contacts<ContactLaw::Corrected, true>(dt, update_history, a, n)
               : wall_contacts<ContactLaw::Corrected, false>(dt, update_history, a, n);
}

int WideLawLanes() { return kLanes; }
#else
// Narrower than a packed row: the pair kernel's own loops do the work.
WideLawMaxima WideLaw(int, bool, double, bool, const WideContacts&, int*, int) { return {-1.0, 0.0}; }
double WideWallLaw(int, bool, double, bool, const WideWallContacts&, int) { return -1.0; }
int WideLawLanes() { return 0; }
#endif
const char* WideLawTarget() { return hwy::TargetName(HWY_TARGET); }

}  // namespace sim::detail::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace sim::detail {

HWY_EXPORT(WideLaw);
HWY_EXPORT(WideWallLaw);
HWY_EXPORT(WideLawLanes);
HWY_EXPORT(WideLawTarget);

WideLawMaxima wide_law(ContactLaw law, bool track, double dt, bool update_history, const WideContacts& a, int* ck,
                       int n) {
  return HWY_DYNAMIC_DISPATCH(WideLaw)(static_cast<int>(law), track, dt, update_history, a, ck, n);
}

double wide_wall_law(ContactLaw law, bool track, double dt, bool update_history, const WideWallContacts& a, int n) {
  return HWY_DYNAMIC_DISPATCH(WideWallLaw)(static_cast<int>(law), track, dt, update_history, a, n);
}

int wide_law_lanes() {
  static const int lanes = HWY_DYNAMIC_DISPATCH(WideLawLanes)();
  return lanes;
}

const char* wide_law_target() { return HWY_DYNAMIC_DISPATCH(WideLawTarget)(); }

}  // namespace sim::detail
#endif
