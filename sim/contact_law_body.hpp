// The contact law's functions over a lane type L (see contact_law.hpp): the
// law once, compiled for each lane type where it is included. contact_law.hpp
// includes it in namespace sim for ScalarLanes; wide_law.cpp includes it again
// inside each Highway target's namespace, so that there it is compiled with
// that target's instructions (a function compiled for another target could
// not be inlined into the wide loops). No include guard on purpose, and no
// includes: everything it names is declared in contact_law.hpp.

template <ContactLaw Law, class L>
inline LawCoefficients<L> law_coefficients(const PairCoefficients& pc) {
  return {L::set(pc.effective_youngs), L::set(pc.effective_shear), L::set(pc.friction),
          L::set(LawRules<Law>::beta(pc)), L::set(pc.sqrt_two_youngs), L::set(pc.sqrt_eight_shear)};
}

// The law for each lane's contact; advances the springs (sx, sy, sz) when
// update_history.
template <ContactLaw Law, class L>
[[gnu::always_inline]] inline LawOutput<L> hertz_law(const LawCoefficients<L>& pc, const LawInput<L>& s,
                                                     typename L::V dt, typename L::V& sx, typename L::V& sy,
                                                     typename L::V& sz, bool update_history) {
  using V = typename L::V;
  using Rules = LawRules<Law>;
  const V zero = L::set(0.0), one = L::set(1.0);
  const V nx = s.nx, ny = s.ny, nz = s.nz;
  const V sqrt_rd = L::sqrt(s.r_eff * s.overlap);
  const V kn = L::set(hertz::kNormal) * pc.youngs * sqrt_rd;
  const V kt = L::set(hertz::kTangential) * pc.shear_mod * sqrt_rd;
  // S_n and S_t share sqrt(sqrt(R* delta) m*): one root for both dampings.
  const V root = L::set(hertz::kDamping) * pc.beta * L::sqrt(sqrt_rd * s.m_eff);
  const V gamma_n = root * pc.s2e;
  const V gamma_t = root * pc.s8g;
  const V vn = s.vrx * nx + s.vry * ny + s.vrz * nz;
  V fn = kn * s.overlap - gamma_n * vn;
  if constexpr (Rules::kClipsNormal) fn = L::select(L::less(fn, zero), zero, fn);
  // Contact-point velocity of i relative to j: v_t + n x (c_i w_i + c_j w_j).
  const V vtx = s.vrx - vn * nx, vty = s.vry - vn * ny, vtz = s.vrz - vn * nz;
  const V vtrx = vtx + (ny * s.lz - nz * s.ly), vtry = vty + (nz * s.lx - nx * s.lz),
          vtrz = vtz + (nx * s.ly - ny * s.lx);
  if (update_history) {
    if constexpr (Law == ContactLaw::Liggghts) {
      sx = sx + vtrx * dt; sy = sy + vtry * dt; sz = sz + vtrz * dt;
      const V rsht = sx * nx + sy * ny + sz * nz;
      sx = sx - rsht * nx; sy = sy - rsht * ny; sz = sz - rsht * nz;
    } else {
      // Rotated into the tangent plane with its length kept, then advanced.
      const V mag2 = sx * sx + sy * sy + sz * sz;
      const V rsht = sx * nx + sy * ny + sz * nz;
      sx = sx - rsht * nx; sy = sy - rsht * ny; sz = sz - rsht * nz;
      const V proj2 = sx * sx + sy * sy + sz * sz;
      const auto some = L::greater(proj2, zero);
      const V keep = L::sqrt(mag2 / L::select(some, proj2, one));
      sx = L::select(some, sx * keep, sx); sy = L::select(some, sy * keep, sy); sz = L::select(some, sz * keep, sz);
      sx = sx + vtrx * dt; sy = sy + vtry * dt; sz = sz + vtrz * dt;
    }
  }
  // The spring alone is compared with the cap (squares: the root is taken only on slip).
  const V nkt = L::neg(kt);
  V ftx = sx * nkt, fty = sy * nkt, ftz = sz * nkt;
  const V spring2 = kt * kt * (sx * sx + sy * sy + sz * sz);
  const V cap = Rules::kClipsNormal ? pc.friction * fn : pc.friction * L::abs(fn);
  const auto slip = L::greater(spring2, cap * cap);
  if (!L::any(slip)) {
    // Sticking everywhere (most contacts of a resting or slowly loaded bed).
    ftx = ftx - gamma_t * vtrx; fty = fty - gamma_t * vtry; ftz = ftz - gamma_t * vtrz;
  } else {
    // Slip: the spring cut back to the cap, no damping (and the history with it).
    const V cut = cap / L::sqrt(L::select(slip, spring2, one));
    ftx = L::select(slip, ftx * cut, ftx - gamma_t * vtrx);
    fty = L::select(slip, fty * cut, fty - gamma_t * vtry);
    ftz = L::select(slip, ftz * cut, ftz - gamma_t * vtrz);
    if (update_history) {
      const V back = L::set(-1.0) / kt;
      sx = L::select(slip, ftx * back, sx); sy = L::select(slip, fty * back, sy); sz = L::select(slip, ftz * back, sz);
    }
  }
  if constexpr (Rules::kCapsWholeTangential) {
    // Sticking: spring + damping capped as well, so |F_t| <= mu F_n always
    // and gross sliding gets exactly mu F_n.
    const V ft2 = ftx * ftx + fty * fty + ftz * ftz;
    const auto over = L::and_not(slip, L::greater(ft2, cap * cap));
    const V scale = cap / L::sqrt(L::select(over, ft2, one));
    ftx = L::select(over, ftx * scale, ftx); fty = L::select(over, fty * scale, fty);
    ftz = L::select(over, ftz * scale, ftz);
  }
  return {fn * nx + ftx, fn * ny + fty, fn * nz + ftz, ftx, fty, ftz, sqrt_rd};
}

template <class L>
[[gnu::always_inline]] inline PairGeometry<L> pair_geometry(const GrainLanes<L>& a, const GrainLanes<L>& b) {
  using V = typename L::V;
  const V dx = a.x - b.x, dy = a.y - b.y, dz = a.z - b.z;
  const V rsum = a.r + b.r;
  const V r = L::sqrt(dx * dx + dy * dy + dz * dz);
  const V overlap = rsum - r;
  PairGeometry<L> g;
  g.ratio = overlap / L::min(a.r, b.r);
  const V ir = L::set(1.0) / r;
  g.in.nx = dx * ir; g.in.ny = dy * ir; g.in.nz = dz * ir;
  g.in.overlap = overlap;
  g.in.vrx = a.vx - b.vx; g.in.vry = a.vy - b.vy; g.in.vrz = a.vz - b.vz;
  const V half = L::set(0.5);
  g.li = a.r - half * overlap; g.lj = b.r - half * overlap;
  g.in.lx = g.li * a.wx + g.lj * b.wx; g.in.ly = g.li * a.wy + g.lj * b.wy; g.in.lz = g.li * a.wz + g.lj * b.wz;
  // R* and m* from one division.
  const V msum = a.m + b.m;
  const V inv = L::set(1.0) / (rsum * msum);
  g.in.r_eff = a.r * b.r * msum * inv;
  g.in.m_eff = a.m * b.m * rsum * inv;
  return g;
}

