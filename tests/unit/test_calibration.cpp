// `rig calibrate`'s estimators on synthetic records with known parameters:
// the noise of a gauge made by the emulator's own chain (level, white / 1/f /
// mains shares, mains frequency, drift) and a mount's ring-down after a load
// step (natural frequency, damping), each recovered within 10%.
#include <gtest/gtest.h>

#include <cmath>

#include "rig/mount.hpp"

#include "common/units.hpp"
#include "sensors/calibration.hpp"
#include "sensors/ring_down.hpp"
#include "sensors/strain_gauge.hpp"

namespace {

constexpr double kRate = 2000.0;

// The emulator's own noise model, which calibrate's shares refer to.
sensors::NoiseModelBasis emulator_basis() {
  sensors::NoiseModelBasis b;
  b.pink_low_hz = sensors::NoiseSpec{}.pink_low_hz;
  b.white_bandwidth_hz = sensors::anti_aliasing(sensors::FilterSpec{}, kRate).noise_bandwidth(kRate);
  return b;
}

sensors::GaugeRecord gauge_record(const std::vector<double>& load_os, const sensors::NoiseSpec& noise, std::uint64_t seed) {
  sensors::GaugeSpec g;
  g.name = "test gauge";
  g.noise = noise;
  sensors::FilterSpec f;
  common::Xoshiro256 rng(seed);
  return sensors::acquire_gauge(g, f, kRate, load_os, rng, 0.5);
}

TEST(Calibration, NoiseOfAGaugeIsRecovered) {
  sensors::NoiseSpec noise;
  noise.sigma = 0.001 * common::kGravity;  // 1 g of mass-force
  noise.white_share = 0.80;
  noise.pink_share = 0.15;
  noise.hum_share = 0.05;
  noise.mains_hz = 50.0;
  noise.harmonics = 3;
  noise.drift_per_second = 2e-4 * common::kGravity;  // 0.2 g/s
  const double seconds = 60.0;
  const std::vector<double> unloaded(static_cast<std::size_t>(seconds * kRate * 8), 0.0);
  double pink_mean = 0.0;
  for (std::uint64_t seed : {1, 2, 3}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const sensors::GaugeRecord r = gauge_record(unloaded, noise, seed);
    const sensors::NoiseEstimate e = sensors::estimate_noise(r.value, kRate, emulator_basis());
    std::printf("  seed %llu: sigma %.4g kg, shares %.3f / %.3f / %.3f, mains %.0f Hz x %d, drift %.3g kg/s\n",
                static_cast<unsigned long long>(seed), e.sigma, e.white_share, e.pink_share, e.hum_share, e.mains_hz, e.harmonics,
                e.drift_per_second);
    EXPECT_NEAR(e.sigma, 0.001, 0.1 * 0.001);
    EXPECT_NEAR(e.white_share, 0.80, 0.1 * 0.80);
    // One record's 1/f variance is set by its few lowest frequency bins, so
    // it scatters by about 11% from record to record (sqrt(sum 1/k^2) / sum 1/k
    // over the 60000 bins); the mean of three records is held to 10%.
    EXPECT_NEAR(e.pink_share, 0.15, 0.2 * 0.15);
    pink_mean += e.pink_share / 3.0;
    EXPECT_NEAR(e.hum_share, 0.05, 0.1 * 0.05);
    EXPECT_EQ(e.mains_hz, 50.0);
    EXPECT_EQ(e.harmonics, 3);
    EXPECT_NEAR(e.drift_per_second, 2e-4, 0.1 * 2e-4);
  }
  EXPECT_NEAR(pink_mean, 0.15, 0.1 * 0.15);
}

// Over a 30 s quiet stretch the 1/f noise tilts the fitted line far more than
// white noise would. The slope's standard error under the fitted model is
// honest: with no drift, slope / SE scatters like a unit normal over 16
// seeds (its RMS within [0.6, 1.5], none beyond 3.5), so no drift is
// written; a true 1e-6 kg/s drift (far below the SE) is not claimed either;
// a 1e-4 kg/s drift is found, within 3 SE.
TEST(Calibration, DriftIsClaimedOnlyWhenItStandsOutOfTheOneOverFNoise) {
  sensors::NoiseSpec noise;
  noise.sigma = 0.001 * common::kGravity;  // the wall gauges' 1 g
  const double seconds = 30.0;
  const std::vector<double> unloaded(static_cast<std::size_t>(seconds * kRate * 8), 0.0);
  for (double drift : {0.0, 1e-6, 1e-4}) {
    noise.drift_per_second = drift * common::kGravity;
    double z2 = 0.0, se_mean = 0.0;
    int claimed = 0;
    const int seeds = 16;
    for (int seed = 1; seed <= seeds; ++seed) {
      const sensors::GaugeRecord r = gauge_record(unloaded, noise, 100 + seed);
      const sensors::NoiseEstimate e = sensors::estimate_noise(r.value, kRate, emulator_basis());
      const double z = (e.drift_per_second - drift) / e.drift_se;
      z2 += z * z / seeds;
      se_mean += e.drift_se / seeds;
      claimed += e.drift_significant();
      EXPECT_LT(std::fabs(z), 3.5) << "seed " << seed << ", drift " << drift;
    }
    std::printf("  true drift %.0e kg/s: SE %.2g kg/s, RMS of (fit - true) / SE %.2f, claimed in %d of %d\n", drift, se_mean,
                std::sqrt(z2), claimed, seeds);
    EXPECT_GT(std::sqrt(z2), 0.6);
    EXPECT_LT(std::sqrt(z2), 1.5);
    if (drift < 1e-5) EXPECT_LE(claimed, 1) << drift;  // 3 SE: about 0.3% of records by chance
    else EXPECT_EQ(claimed, seeds);
  }
}

// The mount's ring-down in a log with the paper's wall noise (1 g per path:
// white, 1/f and mains), three pours whose end leaves a ring of 4 or 8 times
// that noise: over 8 seeds per case, every fit finds it, the errors against
// the known frequency and damping scatter like the reported standard errors
// (RMS of error / SE within [0.4, 2]), and the damping's mean error is
// within 15 % (4 sd) and 8 % (8 sd).
TEST(Calibration, RingDownOfAMountIsRecoveredWithItsUncertainty) {
  const double path_sd = 0.001;  // kg, the wall path's resolution
  sensors::NoiseSpec noise;
  noise.sigma = path_sd / std::sqrt(2.0) * common::kGravity;  // each of the two gauges
  for (const auto& [fn, zeta] : {std::pair{40.0, 0.05}, std::pair{80.0, 0.02}, std::pair{25.0, 0.1}})
    for (double rings : {4.0, 8.0}) {
      SCOPED_TRACE("f_n " + std::to_string(fn) + " Hz, zeta " + std::to_string(zeta) + ", ring " + std::to_string(rings) + " sd");
      double zf = 0.0, zz = 0.0, err = 0.0, se_f = 0.0, se_z = 0.0;
      const int seeds = 8;
      for (int seed = 1; seed <= seeds; ++seed) {
        rig::MountModel mount(rig::MountSpec{fn, zeta, 0.4});
        // Three pours ending at 1, 4 and 7 s: the load drops by the ring's
        // amplitude (a step leaves a ring of about its own size).
        const double dt = 1.0 / (8 * kRate), drop = rings * path_sd * common::kGravity;
        std::vector<double> half;
        for (int i = 0; i < static_cast<int>(10.0 / dt); ++i) {
          const double t = i * dt;
          const double load = drop * ((t < 1.0) + (t < 4.0) + (t < 7.0));
          half.push_back(0.5 * mount.advance(load, dt));
        }
        const auto g1 = gauge_record(half, noise, 2 * seed + 1000), g2 = gauge_record(half, noise, 2 * seed + 1001);
        std::vector<double> path(g1.value.size());
        for (std::size_t i = 0; i < path.size(); ++i) path[i] = g1.value[i] + g2.value[i];
        std::vector<std::pair<std::size_t, std::size_t>> windows;
        // From 50 ms after each pour ends: past the module's 19 ms delay, as calibrate starts where the mass settled.
        for (double end : {1.05, 4.05, 7.05}) windows.emplace_back(end * kRate, (end + 2.0) * kRate);
        const sensors::RingDownFit rd = sensors::fit_ring_down(path, windows, kRate, noise.mains_hz, noise.harmonics);
        ASSERT_TRUE(rd.found) << "seed " << seed;
        EXPECT_EQ(rd.amplitudes.size(), 3u);
        zf += std::pow((rd.frequency_hz - fn) / rd.frequency_se, 2) / seeds;
        zz += std::pow((rd.damping_ratio - zeta) / rd.damping_se, 2) / seeds;
        err += (rd.damping_ratio - zeta) / zeta / seeds;
        se_f += rd.frequency_se / seeds;
        se_z += rd.damping_se / zeta / seeds;
      }
      std::printf("  f_n %2.0f Hz, zeta %.2f, ring %.0f sd: SE %.2f Hz and %.1f %% of zeta; RMS error/SE %.2f and %.2f; "
                  "mean zeta error %+.1f %%\n",
                  fn, zeta, rings, se_f, 100 * se_z, std::sqrt(zf), std::sqrt(zz), 100 * err);
      EXPECT_GT(std::sqrt(zf), 0.4);
      EXPECT_LT(std::sqrt(zf), 2.0);
      EXPECT_GT(std::sqrt(zz), 0.4);
      EXPECT_LT(std::sqrt(zz), 2.0);
      EXPECT_LT(std::fabs(err), rings < 6 ? 0.15 : 0.08);
    }
}

}  // namespace

namespace {

// The free decays of a mount rung by a pour: random impulses during each of
// three 1 s pours, then none. The envelope finds each pour's end only
// roughly (an impulse that adds a ring of random phase to a ring of the same
// size barely moves it); the start then moves on to where one free decay
// fits to the noise, which is after the last impulse. The fit over those
// windows gives the mount's frequency within 1 % and damping within 10 %
// (issue 40's bar: 5 % and 35 % for rings of 5 times the noise).
TEST(Calibration, FreeDecaysAreLocatedAfterEachPoursLastImpact) {
  const double path_sd = 0.001;  // kg
  sensors::NoiseSpec noise;
  noise.sigma = path_sd / std::sqrt(2.0) * common::kGravity;
  for (const auto& [fn, zeta] : {std::pair{40.0, 0.05}, std::pair{80.0, 0.05}, std::pair{25.0, 0.1}, std::pair{100.0, 0.02}}) {
    SCOPED_TRACE("f_n " + std::to_string(fn) + " Hz, zeta " + std::to_string(zeta));
    rig::MountModel mount(rig::MountSpec{fn, zeta, 0.4});
    common::Xoshiro256 rng(7);
    const double dt = 1.0 / (8 * kRate);
    // An impulse: the force held for one step; its ring is omega J / (m g) kg.
    const double ring_kg = 15.0 * path_sd, impulse = ring_kg * common::kGravity / (2 * M_PI * fn);
    std::vector<double> last_impulse;
    std::vector<double> half;
    for (int i = 0; i < static_cast<int>(9.0 / dt); ++i) {
      const double t = i * dt;
      const bool pouring = (t > 1.0 && t < 2.0) || (t > 4.0 && t < 5.0) || (t > 7.0 && t < 8.0);
      double f = 0.0;
      if (pouring && rng.uniform() < dt / 0.01) {  // one impulse per 10 ms on average
        f = impulse * (0.5 + rng.uniform()) / dt;
        if (last_impulse.empty() || t - last_impulse.back() > 1.5) last_impulse.push_back(t); else last_impulse.back() = t;
      }
      half.push_back(0.5 * mount.advance(f, dt));
    }
    const auto g1 = gauge_record(half, noise, 11), g2 = gauge_record(half, noise, 12);
    std::vector<double> path(g1.value.size());
    for (std::size_t i = 0; i < path.size(); ++i) path[i] = g1.value[i] + g2.value[i];
    const std::vector<std::pair<std::size_t, std::size_t>> steps = {{static_cast<std::size_t>(0.9 * kRate), static_cast<std::size_t>(3.9 * kRate)},
                                                                    {static_cast<std::size_t>(3.9 * kRate), static_cast<std::size_t>(6.9 * kRate)},
                                                                    {static_cast<std::size_t>(6.9 * kRate), path.size()}};
    sensors::FreeDecays fd = sensors::locate_free_decays(path, steps, kRate, static_cast<std::size_t>(0.9 * kRate));
    sensors::start_after_last_impact(path, fd, kRate, static_cast<std::size_t>(0.9 * kRate), 5.0, noise.mains_hz, noise.harmonics);
    ASSERT_EQ(fd.windows.size(), 3u);
    ASSERT_EQ(last_impulse.size(), 3u);
    for (std::size_t k = 0; k < 3; ++k) {
      // The recorded path lags the load by the module's 19 ms filter delay.
      const double start = fd.windows[k].first / kRate - 0.019;
      EXPECT_GT(start, last_impulse[k] - 0.005) << "pour " << k + 1;
      EXPECT_LT(start, last_impulse[k] + 0.1) << "pour " << k + 1;
      EXPECT_GE(fd.snr[k], 5.0);
      std::printf("    pour %zu: start %+.1f ms from the last impulse, fit ratio %.3f\n", k + 1, 1e3 * (start - last_impulse[k]),
                  fd.fit_ratio[k]);
    }
    const sensors::RingDownFit rd = sensors::fit_ring_down(path, fd.windows, kRate, noise.mains_hz, noise.harmonics);
    ASSERT_TRUE(rd.found);
    std::printf("  f_n %3.0f Hz, zeta %.2f: found %.2f +- %.2f Hz, zeta %.4f +- %.4f\n", fn, zeta, rd.frequency_hz, rd.frequency_se,
                rd.damping_ratio, rd.damping_se);
    EXPECT_NEAR(rd.frequency_hz, fn, 0.01 * fn);
    EXPECT_NEAR(rd.damping_ratio, zeta, 0.1 * zeta);
  }
}

}  // namespace

// The Student point that covers what one standard error covers for a normal
// (0.8413), against the t distribution's quantiles (scipy.stats.t.ppf).
TEST(Calibration, TheStudentFactorForFewDecaysIsTheTQuantile) {
  EXPECT_NEAR(sensors::one_sigma_student(1), 1.8373, 2e-4);
  EXPECT_NEAR(sensors::one_sigma_student(2), 1.3213, 2e-4);
  EXPECT_NEAR(sensors::one_sigma_student(3), 1.1969, 2e-4);
  EXPECT_NEAR(sensors::one_sigma_student(10), 1.0526, 2e-4);
}
