// The pair law through Highway's widest target (wide_law.hpp) against the
// four-wide law: the same operations lane by lane, so equal to rounding (the
// compiler may fuse a multiply and an add differently in the two): per
// contact on random touching states, and over 1000 steps of an agitated bed.
#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "../support.hpp"
#include "sim/contact_law_x4.hpp"
#include "sim/wide_law.hpp"

using namespace rigtest;

namespace {

std::vector<double> bed(bool wide, sim::ContactLaw law, bool shortcuts, int steps) {
  sim::SimulationSettings set;
  set.law = law;
  set.wide_law = wide;
  if (shortcuts) {  // nothing sleeps here: the tracked kernel (reference loads, stiffest contact)
    set.shortcuts.sleeping = set.shortcuts.adaptive_timestep = true;
    set.shortcuts.max_timestep = 5e-7;
  }
  return agitated_tube_bed(set, steps);
}

}  // namespace

#ifdef __AVX2__
// 203 touching pairs of 4 mm glass beads (overlaps 0 to 2 um, speeds up to
// 0.3 m/s, spins up to 30 rad/s, springs up to 0.1 um, some slipping, some
// sticking): every output of every contact within 1e-9 of the four-wide
// law's, relative to the size of its vector (the bound asked of a wide kernel
// is 1e-6; the two fuse multiply-adds differently).
TEST(WideLaw, EachContactEqualsTheFourWideLaw) {
  const Reference ref = reference_materials();
  const sim::PairCoefficients& pc = ref.table.pair(ref.glass, ref.glass);
  const double m = 2500 * 4.0 / 3.0 * M_PI * 8e-9;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int n = 203;
  std::vector<double> xr(8 * n), vm(8 * n), wq(8 * n), s0(3 * n);
  for (int c = 0; c < n; ++c) {
    const int i = 2 * c, j = i + 1;
    double dir[3] = {u(rng), u(rng), u(rng)};
    const double len = std::sqrt(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]);
    const double gap = 0.004 - 1e-6 * (1.0 + u(rng));
    for (int f = 0; f < 3; ++f) {
      xr[4 * i + f] = 0.02 * u(rng);
      xr[4 * j + f] = xr[4 * i + f] + dir[f] / len * gap;
      s0[3 * c + f] = 1e-7 * u(rng);
    }
    for (int q : {i, j}) {
      xr[4 * q + 3] = 0.002;
      for (int f = 0; f < 3; ++f) { vm[4 * q + f] = 0.3 * u(rng); wq[4 * q + f] = 30.0 * u(rng); }
      vm[4 * q + 3] = m;
      wq[4 * q + 3] = 1.0 / m;
    }
  }
  for (sim::ContactLaw law : {sim::ContactLaw::Liggghts, sim::ContactLaw::Corrected}) {
    sim::detail::WideLawBatch b;
    b.start(n);
    for (int c = 0; c < n; ++c) b.push(xr.data(), vm.data(), wq.data(), 2 * c, 2 * c + 1, s0[3 * c], s0[3 * c + 1], s0[3 * c + 2]);
    b.pad();
    sim::detail::wide_law(law, true, pc, 5e-7, true, b);
    double worst = 0.0;
    int slipping = 0;
    for (int c = 0; c < n; c += 4) {
      int ii[4], jj[4];
      const sim::PairCoefficients* pcs[4];
      for (int l = 0; l < 4; ++l) {
        const int q = std::min(c + l, n - 1);
        ii[l] = 2 * q; jj[l] = 2 * q + 1; pcs[l] = &pc;
      }
      using sim::detail::V4;
      auto lanes = [&](int f) { return _mm256_set_pd(s0[3 * (jj[3] / 2) + f], s0[3 * (jj[2] / 2) + f], s0[3 * (jj[1] / 2) + f], s0[3 * (jj[0] / 2) + f]); };
      const auto o = law == sim::ContactLaw::Liggghts
          ? sim::detail::hertz_history_x4<sim::ContactLaw::Liggghts, true>(xr.data(), vm.data(), wq.data(), ii, jj, lanes(0), lanes(1), lanes(2), pcs, &pc, 5e-7, true)
          : sim::detail::hertz_history_x4<sim::ContactLaw::Corrected, true>(xr.data(), vm.data(), wq.data(), ii, jj, lanes(0), lanes(1), lanes(2), pcs, &pc, 5e-7, true);
      for (int l = 0; l < 4 && c + l < n; ++l) {
        const int q = c + l;
        const double fscale = std::sqrt(o.fx[l] * o.fx[l] + o.fy[l] * o.fy[l] + o.fz[l] * o.fz[l]);
        const double sscale = std::sqrt(o.sx[l] * o.sx[l] + o.sy[l] * o.sy[l] + o.sz[l] * o.sz[l]) + 1e-30;
        const double qscale = std::sqrt(o.qx[l] * o.qx[l] + o.qy[l] * o.qy[l] + o.qz[l] * o.qz[l]) + 1e-30;
        const double pairs[][3] = {{o.fx[l], b.fx[q], fscale}, {o.fy[l], b.fy[q], fscale}, {o.fz[l], b.fz[q], fscale},
                                   {o.qx[l], b.qx[q], qscale}, {o.qy[l], b.qy[q], qscale}, {o.qz[l], b.qz[q], qscale},
                                   {o.sx[l], b.sx[q], sscale}, {o.sy[l], b.sy[q], sscale}, {o.sz[l], b.sz[q], sscale},
                                   {o.li[l], b.li[q], 0.002}, {o.lj[l], b.lj[q], 0.002}, {o.fn_ref[l], b.fn_ref[q], fscale}};
        for (const auto& p : pairs) worst = std::max(worst, std::fabs(p[0] - p[1]) / p[2]);
        // A slipping contact's spring is cut to the cap: |k_t s| = mu |F_n|.
        const double spring = std::sqrt(s0[3 * q] * s0[3 * q] + s0[3 * q + 1] * s0[3 * q + 1] + s0[3 * q + 2] * s0[3 * q + 2]);
        slipping += spring > 0.0 && sscale < 0.999 * spring;
      }
    }
    std::printf("%s law on %s (%d doubles): worst relative difference %.2e, %d of %d contacts slipping\n",
                law == sim::ContactLaw::Liggghts ? "LIGGGHTS" : "corrected", sim::detail::wide_law_target(),
                sim::detail::wide_law_lanes(), worst, slipping, n);
    EXPECT_LT(worst, 1e-9);
    EXPECT_GT(slipping, 10);  // both branches of the cap are exercised
    EXPECT_GT(n - slipping, 10);
  }
}
#endif

// The whole bed over 1000 steps (positions to 1e-12 m), brute force and with
// the tracked kernel, both laws.
TEST(WideLaw, BedEqualsTheFourWideLawToRounding) {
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
