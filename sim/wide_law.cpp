// See wide_law.hpp. This file is compiled once per x86 level by Highway's
// foreach_target (it includes itself); the law below is written once, in
// Highway's portable operations.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "sim/wide_law.cpp"
#include "hwy/foreach_target.h"  // IWYU pragma: keep
#include "hwy/highway.h"
#include "sim/wide_law.hpp"

HWY_BEFORE_NAMESPACE();
namespace sim::detail::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

template <ContactLaw Law, bool Track>
WideLawMaxima law_lanes(const PairCoefficients& pc, double dt, bool update_history, WideLawBatch& b) {
  const hn::ScalableTag<double> d;
  using V = hn::Vec<decltype(d)>;
  const int L = static_cast<int>(hn::Lanes(d));
  const V youngs = hn::Set(d, pc.effective_youngs), shear_mod = hn::Set(d, pc.effective_shear);
  const V friction = hn::Set(d, pc.friction);
  const V beta = hn::Set(d, Law == ContactLaw::Liggghts ? pc.beta : pc.beta_clipped);
  const V s2e = hn::Set(d, pc.sqrt_two_youngs), s8g = hn::Set(d, pc.sqrt_eight_shear);
  const V stiffness = hn::Set(d, pc.step_stiffness);
  const V zero = hn::Zero(d), one = hn::Set(d, 1.0), half = hn::Set(d, 0.5), vdt = hn::Set(d, dt);
  V ratio_max = zero, omega2_max = zero;
  for (int c = 0; c < b.padded; c += L) {
    V xi, yi, zi, ri, xj, yj, zj, rj, vxi, vyi, vzi, mi, vxj, vyj, vzj, mj, wxi, wyi, wzi, imi, wxj, wyj, wzj, imj;
    hn::LoadInterleaved4(d, b.xi.data() + 4 * c, xi, yi, zi, ri);
    hn::LoadInterleaved4(d, b.xj.data() + 4 * c, xj, yj, zj, rj);
    hn::LoadInterleaved4(d, b.vi.data() + 4 * c, vxi, vyi, vzi, mi);
    hn::LoadInterleaved4(d, b.vj.data() + 4 * c, vxj, vyj, vzj, mj);
    hn::LoadInterleaved4(d, b.wi.data() + 4 * c, wxi, wyi, wzi, imi);
    hn::LoadInterleaved4(d, b.wj.data() + 4 * c, wxj, wyj, wzj, imj);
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
    V sx = hn::LoadU(d, b.sx.data() + c), sy = hn::LoadU(d, b.sy.data() + c), sz = hn::LoadU(d, b.sz.data() + c);
    // The law (hertz_law_x4's operations, in its order).
    const V sqrt_rd = hn::Sqrt(r_eff * overlap);
    const V kn = hn::Set(d, 4.0 / 3.0) * youngs * sqrt_rd;
    const V kt = hn::Set(d, 8.0) * shear_mod * sqrt_rd;
    const V root = hn::Set(d, -2.0 * kSqrtFiveSixths) * beta * hn::Sqrt(sqrt_rd * m_eff);
    const V gamma_n = root * s2e;
    const V gamma_t = root * s8g;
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
    const V cap = Law == ContactLaw::Liggghts ? friction * hn::Abs(fn) : friction * fn;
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
    hn::StoreU(fx, d, b.fx.data() + c); hn::StoreU(fy, d, b.fy.data() + c); hn::StoreU(fz, d, b.fz.data() + c);
    hn::StoreU(ny * ftz - nz * fty, d, b.qx.data() + c);
    hn::StoreU(nz * ftx - nx * ftz, d, b.qy.data() + c);
    hn::StoreU(nx * fty - ny * ftx, d, b.qz.data() + c);
    hn::StoreU(li, d, b.li.data() + c); hn::StoreU(lj, d, b.lj.data() + c);
    hn::StoreU(sx, d, b.sx.data() + c); hn::StoreU(sy, d, b.sy.data() + c); hn::StoreU(sz, d, b.sz.data() + c);
    if constexpr (Track) {
      hn::StoreU(fx * nx + fy * ny + fz * nz, d, b.fn_ref.data() + c);
      // 1/m* = 1/m_i + 1/m_j (the w rows carry 1/m in their fourth lane)
      omega2_max = hn::Max(omega2_max, stiffness * sqrt_rd * (imi + imj));
    }
  }
  // Padding lanes repeat a real contact, so they change no maximum.
  return {hn::GetLane(hn::MaxOfLanes(d, ratio_max)), hn::GetLane(hn::MaxOfLanes(d, omega2_max))};
}

WideLawMaxima WideLaw(int law, bool track, const PairCoefficients& pc, double dt, bool update_history, WideLawBatch& b) {
  if (law == static_cast<int>(ContactLaw::Liggghts))
    return track ? law_lanes<ContactLaw::Liggghts, true>(pc, dt, update_history, b)
                 : law_lanes<ContactLaw::Liggghts, false>(pc, dt, update_history, b);
  return track ? law_lanes<ContactLaw::Corrected, true>(pc, dt, update_history, b)
               : law_lanes<ContactLaw::Corrected, false>(pc, dt, update_history, b);
}

int WideLawLanes() { return static_cast<int>(hn::Lanes(hn::ScalableTag<double>())); }
const char* WideLawTarget() { return hwy::TargetName(HWY_TARGET); }

}  // namespace sim::detail::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace sim::detail {

HWY_EXPORT(WideLaw);
HWY_EXPORT(WideLawLanes);
HWY_EXPORT(WideLawTarget);

WideLawMaxima wide_law(ContactLaw law, bool track, const PairCoefficients& pc, double dt, bool update_history,
                       WideLawBatch& b) {
  return HWY_DYNAMIC_DISPATCH(WideLaw)(static_cast<int>(law), track, pc, dt, update_history, b);
}

int wide_law_lanes() {
  static const int lanes = HWY_DYNAMIC_DISPATCH(WideLawLanes)();
  return lanes;
}

const char* wide_law_target() { return HWY_DYNAMIC_DISPATCH(WideLawTarget)(); }

void WideLawBatch::start(int capacity) {
  const std::size_t need = static_cast<std::size_t>(capacity) + 16;  // + the padding of the widest vector
  if (sx.size() < need) {
    for (auto* v : {&xi, &xj, &vi, &vj, &wi, &wj}) v->resize(4 * need);
    for (auto* v : {&sx, &sy, &sz, &fx, &fy, &fz, &qx, &qy, &qz, &li, &lj, &fn_ref}) v->resize(need);
  }
  size = padded = 0;
}

void WideLawBatch::pad() {
  const int lanes = wide_law_lanes();
  padded = size;
  if (size == 0) return;
  while (padded % lanes != 0) {
    const std::size_t to = 4 * static_cast<std::size_t>(padded), from = 4 * static_cast<std::size_t>(size - 1);
    for (auto* v : {&xi, &xj, &vi, &vj, &wi, &wj})
      for (int f = 0; f < 4; ++f) (*v)[to + f] = (*v)[from + f];
    sx[padded] = sx[size - 1]; sy[padded] = sy[size - 1]; sz[padded] = sz[size - 1];
    ++padded;
  }
}

}  // namespace sim::detail
#endif
