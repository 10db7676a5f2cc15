// The pair law through Highway's widest target (wide_law.hpp) against the
// four-wide law: the same operations lane by lane and the sums in the same
// order, so equal to rounding: per contact on random touching states, and
// over 1000 steps of an agitated bed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <random>

#include "../support.hpp"
#include "sim/contact_law_x4.hpp"
#include "sim/packed_rows.hpp"
#include "sim/wide_law.hpp"

using namespace rigtest;

namespace {

double norm3(double a, double b, double c) { return std::sqrt(a * a + b * b + c * c); }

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
// 203 touching pairs of 4 mm beads (overlaps 0 to 2 um, speeds up to 0.3 m/s,
// spins up to 30 rad/s, springs up to 0.1 um, some slipping, some sticking),
// each grain in one contact, so its sums are that contact's outputs: every
// output within 1e-9 of the four-wide law's, relative to the size of its
// vector (the bound asked of a wide kernel is 1e-6), with one pair kind and
// with a table of kinds (every third grain steel), for both laws. Not bit for
// bit: GCC fuses multiplies and adds (C++'s default contraction) in the two
// differently.
TEST(WideLaw, EachContactEqualsTheFourWideLawToRounding) {
  const Reference ref = reference_materials();
  const double m = 2500 * 4.0 / 3.0 * M_PI * 8e-9;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int n = 203;
  using sim::detail::kRecord;
  using sim::detail::kSumRecord;
  sim::detail::LineBuffer records;  // the grains' packed rows (packed_rows.hpp)
  records.resize_doubles(static_cast<std::size_t>(kRecord) * 2 * n);
  double* const xr = records.data();
  double* const vm = xr + sim::detail::kVelocityRow;
  double* const wq = xr + sim::detail::kSpinRow;
  std::vector<double> s0(3 * n);
  std::vector<int> row(n), nb(n), mat(2 * n);
  for (int c = 0; c < n; ++c) {
    const int i = 2 * c, j = i + 1;
    row[c] = i; nb[c] = j;
    double dir[3] = {u(rng), u(rng), u(rng)};
    const double len = std::sqrt(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]);
    const double gap = 0.004 - 1e-6 * (1.0 + u(rng));
    for (int f = 0; f < 3; ++f) {
      xr[kRecord * i + f] = 0.02 * u(rng);
      xr[kRecord * j + f] = xr[kRecord * i + f] + dir[f] / len * gap;
      s0[3 * c + f] = 1e-7 * u(rng);
    }
    for (int q : {i, j}) {
      xr[kRecord * q + 3] = 0.002;
      for (int f = 0; f < 3; ++f) { vm[kRecord * q + f] = 0.3 * u(rng); wq[kRecord * q + f] = 30.0 * u(rng); }
      vm[kRecord * q + 3] = m;
      wq[kRecord * q + 3] = 1.0 / m;
      mat[q] = q % 3 == 0 ? ref.steel : ref.glass;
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
      const sim::detail::WideContacts wc{xr, vm, wq, row.data(), nb.data(), sx.data(), sy.data(),
                                         sz.data(), nref.data(), f4, t4, nullptr, nullptr, nullptr,
                                         nullptr, nullptr, nullptr, one_kind ? &gg : nullptr, ref.table.pair_data(),
                                         ref.table.pair_stride(), mat.data()};
      sim::detail::wide_law(law, true, 5e-7, true, wc, ck.data(), n);
      int differ = 0, slipping = 0;
      double worst = 0.0;
      for (int c = 0; c < n; c += 4) {
        int ii[4], jj[4];
        const sim::PairCoefficients* pcs[4];
        for (int l = 0; l < 4; ++l) {
          const int q = std::min(c + l, n - 1);
          ii[l] = 2 * q; jj[l] = 2 * q + 1;
          pcs[l] = one_kind ? &gg : &ref.table.pair(mat[ii[l]], mat[jj[l]]);
        }
        auto lanes = [&](int f) { return _mm256_set_pd(s0[3 * (jj[3] / 2) + f], s0[3 * (jj[2] / 2) + f], s0[3 * (jj[1] / 2) + f], s0[3 * (jj[0] / 2) + f]); };
        const auto o = law == sim::ContactLaw::Liggghts
            ? sim::detail::hertz_history_x4<sim::ContactLaw::Liggghts, true>(xr, vm, wq, ii, jj, lanes(0), lanes(1), lanes(2), pcs, one_kind ? &gg : nullptr, 5e-7, true)
            : sim::detail::hertz_history_x4<sim::ContactLaw::Corrected, true>(xr, vm, wq, ii, jj, lanes(0), lanes(1), lanes(2), pcs, one_kind ? &gg : nullptr, 5e-7, true);
        for (int l = 0; l < 4 && c + l < n; ++l) {
          const int q = c + l, i = 2 * q, j = i + 1;
          const double li = o.li[l], lj = o.lj[l];
          const double want[] = {o.fx[l], o.fy[l], o.fz[l], -o.fx[l], -o.fy[l], -o.fz[l],
                                 -(li * o.qx[l]), -(li * o.qy[l]), -(li * o.qz[l]),
                                 -(lj * o.qx[l]), -(lj * o.qy[l]), -(lj * o.qz[l]),
                                 o.sx[l], o.sy[l], o.sz[l], o.fn_ref[l]};
          const double* fi = f4 + kSumRecord * i; const double* fj = f4 + kSumRecord * j;
          const double* ti = t4 + kSumRecord * i; const double* tj = t4 + kSumRecord * j;
          const double got[] = {fi[0], fi[1], fi[2], fj[0], fj[1], fj[2], ti[0], ti[1], ti[2], tj[0], tj[1], tj[2],
                                sx[q], sy[q], sz[q], nref[q]};
          const double scale[] = {norm3(o.fx[l], o.fy[l], o.fz[l]), norm3(o.qx[l], o.qy[l], o.qz[l]) * 0.002,
                                  norm3(o.sx[l], o.sy[l], o.sz[l]) + 1e-30};
          for (int f = 0; f < 16; ++f) {
            differ += std::memcmp(&want[f], &got[f], sizeof(double)) != 0;
            const double sc = f < 6 || f == 15 ? scale[0] : f < 12 ? scale[1] : scale[2];
            worst = std::max(worst, std::fabs(want[f] - got[f]) / sc);
          }
          // A slipping contact's spring is cut to the cap: |k_t s| = mu |F_n|.
          const double before = std::sqrt(s0[3 * q] * s0[3 * q] + s0[3 * q + 1] * s0[3 * q + 1] + s0[3 * q + 2] * s0[3 * q + 2]);
          const double after = std::sqrt(sx[q] * sx[q] + sy[q] * sy[q] + sz[q] * sz[q]);
          slipping += after < 0.999 * before;
        }
      }
      std::printf("%s law, %s, on %s (%d doubles): %d of %d outputs differ in their last bits, worst by %.1e of "
                  "their vector, %d of %d contacts slipping\n",
                  law == sim::ContactLaw::Liggghts ? "LIGGGHTS" : "corrected", one_kind ? "one kind" : "table",
                  sim::detail::wide_law_target(), sim::detail::wide_law_lanes(), differ, 16 * n, worst, slipping, n);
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
