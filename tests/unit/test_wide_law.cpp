// The contact law through Highway's widest target (wide_law.hpp) against the
// same law one contact at a time (hertz_history): the same operations lane by
// lane and the sums in the same order, so equal to rounding: per grain-grain
// and grain-wall contact on random touching states, and over 1000 steps of an
// agitated bed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <random>

#include "../support.hpp"
#include "sim/contact_law.hpp"
#include "sim/packed_rows.hpp"
#include "sim/wide_law.hpp"

using namespace rigtest;
using sim::detail::kRecord;
using sim::detail::kSumRecord;

namespace {

double norm3(double a, double b, double c) { return std::sqrt(a * a + b * b + c * c); }

std::vector<double> bed(bool wide, sim::ContactLaw law, bool shortcuts, int steps) {
  sim::SimulationSettings set;
  set.law = law;
  set.four_wide_contacts = wide;
  if (shortcuts) {  // nothing sleeps here: the tracked kernel (reference loads, stiffest contact)
    set.shortcuts.sleeping = set.shortcuts.adaptive_timestep = true;
    set.shortcuts.max_timestep = 5e-7;
  }
  return agitated_tube_bed(set, steps);
}

// Random 4 mm beads' packed rows: speeds up to 0.3 m/s, spins up to 30 rad/s;
// every third grain steel, the rest glass.
struct Grains {
  sim::detail::LineBuffer records;
  double *xr, *vm, *wq;
  std::vector<int> mat;
  Grains(int n, const Reference& ref, std::mt19937_64& rng) : mat(n) {
    records.resize_doubles(static_cast<std::size_t>(kRecord) * n);
    xr = records.data();
    vm = xr + sim::detail::kVelocityRow;
    wq = xr + sim::detail::kSpinRow;
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const double m = 2500 * 4.0 / 3.0 * M_PI * 8e-9;
    for (int q = 0; q < n; ++q) {
      for (int f = 0; f < 3; ++f) {
        xr[kRecord * q + f] = 0.02 * u(rng);
        vm[kRecord * q + f] = 0.3 * u(rng);
        wq[kRecord * q + f] = 30.0 * u(rng);
      }
      xr[kRecord * q + 3] = 0.002;
      vm[kRecord * q + 3] = m;
      wq[kRecord * q + 3] = 1.0 / m;
      mat[q] = q % 3 == 0 ? ref.steel : ref.glass;
    }
  }
  sim::ContactState wall_state(int q, const Vec3& n, double overlap) const {
    const double* x = xr + kRecord * q;
    const double* v = vm + kRecord * q;
    const double* w = wq + kRecord * q;
    const double c = x[3] - 0.5 * overlap;
    return {n, overlap, Vec3{v[0], v[1], v[2]}, Vec3{w[0], w[1], w[2]} * c, x[3], v[3]};
  }
};

struct Worst {
  int differ = 0;
  double worst = 0.0;
  void add(double want, double got, double scale) {
    differ += std::memcmp(&want, &got, sizeof(double)) != 0;
    worst = std::max(worst, std::fabs(want - got) / scale);
  }
};

// Whether the wide law runs here. An AVX2 build runs only on a CPU with
// AVX2, so there it must (four lanes or more); elsewhere, without a wide
// target, both entry points must answer -1, which sends the callers to the
// one-contact loops.
bool wide_target_here() {
  const int lanes = sim::detail::wide_law_lanes();
#ifdef __AVX2__
  EXPECT_GE(lanes, 4) << sim::detail::wide_law_target();
#endif
  if (lanes > 0) return true;
  sim::detail::WideContacts pairs{};
  sim::detail::WideWallContacts walls{};
  int ck[8] = {};
  EXPECT_LT(sim::detail::wide_law(sim::ContactLaw::Liggghts, false, 1e-7, true, pairs, ck, 0).ratio, 0.0);
  EXPECT_LT(sim::detail::wide_wall_law(sim::ContactLaw::Liggghts, false, 1e-7, true, walls, 0), 0.0);
  return false;
}

}  // namespace

// 203 touching pairs of 4 mm beads (overlaps 0 to 2 um, springs up to 0.1 um,
// some slipping, some sticking), each grain in one contact, so its sums are
// that contact's outputs: every output within 1e-9 of the one-contact law's,
// relative to the size of its vector, with one pair kind and with a table of
// kinds, for both laws. Not bit for bit: GCC fuses multiplies and adds
// (C++'s default contraction) in the scalar and the vector code differently.
TEST(WideLaw, EachPairEqualsTheOneContactLawToRounding) {
  if (!wide_target_here()) return;
  const Reference ref = reference_materials();
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int n = 203;
  Grains g(2 * n, ref, rng);
  std::vector<double> s0(3 * n);
  std::vector<int> row(n), nb(n);
  for (int c = 0; c < n; ++c) {
    const int i = 2 * c, j = i + 1;
    row[c] = i; nb[c] = j;
    double dir[3] = {u(rng), u(rng), u(rng)};
    const double len = norm3(dir[0], dir[1], dir[2]);
    const double gap = 0.004 - 1e-6 * (1.0 + u(rng));
    for (int f = 0; f < 3; ++f) {
      g.xr[kRecord * j + f] = g.xr[kRecord * i + f] + dir[f] / len * gap;
      s0[3 * c + f] = 1e-7 * u(rng);
    }
  }
  for (bool one_kind : {true, false})
    for (sim::ContactLaw law : {sim::ContactLaw::Liggghts, sim::ContactLaw::Corrected}) {
      std::vector<double> sx(n), sy(n), sz(n), nref(n, 0.0);
      sim::detail::LineBuffer sums;
      sums.resize_doubles(static_cast<std::size_t>(kSumRecord) * 2 * n);
      double* const f4 = sums.data();
      double* const t4 = f4 + sim::detail::kTorqueRow;
      std::fill(f4, f4 + kSumRecord * 2 * n, 0.0);
      for (int c = 0; c < n; ++c) { sx[c] = s0[3 * c]; sy[c] = s0[3 * c + 1]; sz[c] = s0[3 * c + 2]; }
      std::vector<int> ck(n + 16);
      for (int c = 0; c < n; ++c) ck[c] = c;
      const sim::PairCoefficients& gg = ref.table.pair(ref.glass, ref.glass);
      const sim::detail::WideContacts wc{g.xr, g.vm, g.wq, row.data(), nb.data(), sx.data(), sy.data(),
                                         sz.data(), nref.data(), f4, t4, nullptr, nullptr, nullptr,
                                         nullptr, nullptr, nullptr, one_kind ? &gg : nullptr, ref.table.pair_data(),
                                         ref.table.pair_stride(), g.mat.data()};
      sim::detail::wide_law(law, true, 5e-7, true, wc, ck.data(), n);
      Worst w;
      int slipping = 0;
      for (int c = 0; c < n; ++c) {
        const int i = 2 * c, j = i + 1;
        const double *a = g.xr + kRecord * i, *b = g.xr + kRecord * j;
        const double *va = g.vm + kRecord * i, *vb = g.vm + kRecord * j;
        const double *wa = g.wq + kRecord * i, *wb = g.wq + kRecord * j;
        using L = sim::ScalarLanes;
        const sim::GrainLanes<L> gi{a[0], a[1], a[2], a[3], va[0], va[1], va[2], va[3], wa[0], wa[1], wa[2], wa[3]};
        const sim::GrainLanes<L> gj{b[0], b[1], b[2], b[3], vb[0], vb[1], vb[2], vb[3], wb[0], wb[1], wb[2], wb[3]};
        const sim::PairGeometry<L> geo = sim::pair_geometry(gi, gj);
        const sim::ContactState st{Vec3{geo.in.nx, geo.in.ny, geo.in.nz}, geo.in.overlap,
                                   Vec3{geo.in.vrx, geo.in.vry, geo.in.vrz}, Vec3{geo.in.lx, geo.in.ly, geo.in.lz},
                                   geo.in.r_eff, geo.in.m_eff};
        const sim::PairCoefficients& pc = one_kind ? gg : ref.table.pair(g.mat[i], g.mat[j]);
        Vec3 spring{s0[3 * c], s0[3 * c + 1], s0[3 * c + 2]};
        const sim::ContactForce cf = law == sim::ContactLaw::Liggghts
                                         ? sim::hertz_history<sim::ContactLaw::Liggghts>(pc, st, 5e-7, spring, true)
                                         : sim::hertz_history<sim::ContactLaw::Corrected>(pc, st, 5e-7, spring, true);
        const Vec3 q = cross(st.normal, cf.tangential);
        const double want[] = {cf.force.x, cf.force.y, cf.force.z, -cf.force.x, -cf.force.y, -cf.force.z,
                               -(geo.li * q.x), -(geo.li * q.y), -(geo.li * q.z),
                               -(geo.lj * q.x), -(geo.lj * q.y), -(geo.lj * q.z),
                               spring.x, spring.y, spring.z, dot(cf.force, st.normal)};
        const double *fi = f4 + kSumRecord * i, *fj = f4 + kSumRecord * j;
        const double *ti = t4 + kSumRecord * i, *tj = t4 + kSumRecord * j;
        const double got[] = {fi[0], fi[1], fi[2], fj[0], fj[1], fj[2], ti[0], ti[1], ti[2], tj[0], tj[1], tj[2],
                              sx[c], sy[c], sz[c], nref[c]};
        const double scale[] = {norm(cf.force), norm(q) * 0.002, norm(spring) + 1e-30};
        for (int f = 0; f < 16; ++f) w.add(want[f], got[f], f < 6 || f == 15 ? scale[0] : f < 12 ? scale[1] : scale[2]);
        // A slipping contact's spring is cut to the cap: |k_t s| = mu |F_n|.
        slipping += norm(spring) < 0.999 * norm3(s0[3 * c], s0[3 * c + 1], s0[3 * c + 2]);
      }
      std::printf("%s law, %s, on %s (%d doubles): %d of %d outputs differ in their last bits, worst by %.1e of "
                  "their vector, %d of %d contacts slipping\n",
                  law == sim::ContactLaw::Liggghts ? "LIGGGHTS" : "corrected", one_kind ? "one kind" : "table",
                  sim::detail::wide_law_target(), sim::detail::wide_law_lanes(), w.differ, 16 * n, w.worst, slipping,
                  n);
      EXPECT_LT(w.worst, 1e-9);
      EXPECT_GT(slipping, 10);  // both branches of the cap are exercised
      EXPECT_GT(n - slipping, 10);
    }
}

// 101 grains pressed into a wall (normals in every direction, overlaps 0 to
// 2 um, the wall moving at 0.1 m/s): force, n x F_t, spring and the adaptive
// step's omega^2 within 1e-9 of the one-contact law's, both laws, one pair
// kind and a table (glass and steel grains on PMMA).
TEST(WideLaw, EachWallContactEqualsTheOneContactLawToRounding) {
  if (!wide_target_here()) return;
  const Reference ref = reference_materials();
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int n = 101;
  Grains g(n, ref, rng);
  std::vector<int> grain(n);
  std::vector<double> nx(n), ny(n), nz(n), overlap(n);
  std::vector<Vec3> s0(n);
  for (int q = 0; q < n; ++q) {
    grain[q] = n - 1 - q;  // not in grain order
    const Vec3 d{u(rng), u(rng), u(rng)};
    const Vec3 e = d * (1.0 / norm(d));
    nx[q] = e.x; ny[q] = e.y; nz[q] = e.z;
    overlap[q] = 1e-6 * (1.0 + u(rng));
    s0[grain[q]] = Vec3{u(rng), u(rng), u(rng)} * 1e-7;
  }
  const Vec3 wall_v{0.1, 0.0, 0.0};
  for (bool one_kind : {true, false})
    for (sim::ContactLaw law : {sim::ContactLaw::Liggghts, sim::ContactLaw::Corrected}) {
      std::vector<Vec3> shear = s0;
      std::vector<double> fx(n), fy(n), fz(n), qx(n), qy(n), qz(n);
      const sim::PairCoefficients& gp = ref.table.pair(ref.glass, ref.pmma);
      const sim::detail::WideWallContacts a{g.xr, g.vm, g.wq, grain.data(), nx.data(), ny.data(), nz.data(),
                                            overlap.data(), shear.data(), wall_v, one_kind ? &gp : nullptr,
                                            ref.table.pair_data(), ref.table.pair_stride(), g.mat.data(), ref.pmma,
                                            fx.data(), fy.data(), fz.data(), qx.data(), qy.data(), qz.data()};
      const double omega2 = sim::detail::wide_wall_law(law, true, 5e-7, true, a, n);
      Worst w;
      double omega2_want = 0.0;
      for (int q = 0; q < n; ++q) {
        const int i = grain[q];
        sim::ContactState st = g.wall_state(i, Vec3{nx[q], ny[q], nz[q]}, overlap[q]);
        st.v_rel = st.v_rel - wall_v;
        const sim::PairCoefficients& pc = one_kind ? gp : ref.table.pair(g.mat[i], ref.pmma);
        Vec3 spring = s0[i];
        const sim::ContactForce cf = law == sim::ContactLaw::Liggghts
                                         ? sim::hertz_history<sim::ContactLaw::Liggghts>(pc, st, 5e-7, spring, true)
                                         : sim::hertz_history<sim::ContactLaw::Corrected>(pc, st, 5e-7, spring, true);
        const Vec3 nxf = cross(st.normal, cf.tangential);
        omega2_want = std::max(omega2_want, pc.step_stiffness * std::sqrt(st.r_eff * st.overlap) / st.m_eff);
        const double want[] = {cf.force.x, cf.force.y, cf.force.z, nxf.x, nxf.y, nxf.z, spring.x, spring.y, spring.z};
        const double got[] = {fx[q], fy[q], fz[q], qx[q], qy[q], qz[q], shear[i].x, shear[i].y, shear[i].z};
        for (int f = 0; f < 9; ++f) w.add(want[f], got[f], f < 3 ? norm(cf.force) : f < 6 ? norm(nxf) + 1e-30 : norm(spring) + 1e-30);
      }
      std::printf("wall, %s law, %s: %d of %d outputs differ in their last bits, worst by %.1e of their vector\n",
                  law == sim::ContactLaw::Liggghts ? "LIGGGHTS" : "corrected", one_kind ? "one kind" : "table",
                  w.differ, 9 * n, w.worst);
      EXPECT_LT(w.worst, 1e-9);
      EXPECT_NEAR(omega2, omega2_want, 1e-12 * omega2_want);
    }
}

// The whole bed over 1000 steps (positions to 1e-12 m), brute force and with
// the tracked kernel, both laws.
TEST(WideLaw, BedEqualsTheOneContactLoopsToRounding) {
  for (sim::ContactLaw law : {sim::ContactLaw::Liggghts, sim::ContactLaw::Corrected})
    for (bool shortcuts : {false, true}) {
      const auto a = bed(true, law, shortcuts, 1000), b = bed(false, law, shortcuts, 1000);
      ASSERT_EQ(a.size(), b.size());
      const std::size_t n = (a.size() - 4) / 11;
      double worst = 0.0;
      for (std::size_t k = 0; k < 3 * n; ++k) worst = std::max(worst, std::fabs(a[k] - b[k]));  // positions, m
      EXPECT_LT(worst, 1e-12) << "law " << static_cast<int>(law) << ", shortcuts " << shortcuts;
    }
}
