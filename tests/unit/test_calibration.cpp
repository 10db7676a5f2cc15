// `rig calibrate`'s estimators on synthetic records with known parameters:
// the noise of a gauge made by the emulator's own chain (level, white / 1/f /
// mains shares, mains frequency, drift) and a mount's ring-down after a load
// step (natural frequency, damping), each recovered within 10%.
#include <gtest/gtest.h>

#include <cmath>

#include "rig/mount.hpp"
#include "sensors/calibration.hpp"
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
  sensors::Xoshiro256 rng(seed);
  return sensors::acquire_gauge(g, f, kRate, load_os, rng, 0.5);
}

TEST(Calibration, NoiseOfAGaugeIsRecovered) {
  sensors::NoiseSpec noise;
  noise.sigma = 0.001 * sensors::kStandardGravity;  // 1 g of mass-force
  noise.white_share = 0.80;
  noise.pink_share = 0.15;
  noise.hum_share = 0.05;
  noise.mains_hz = 50.0;
  noise.harmonics = 3;
  noise.drift_per_second = 2e-4 * sensors::kStandardGravity;  // 0.2 g/s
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
  noise.sigma = 0.001 * sensors::kStandardGravity;  // the wall gauges' 1 g
  const double seconds = 30.0;
  const std::vector<double> unloaded(static_cast<std::size_t>(seconds * kRate * 8), 0.0);
  for (double drift : {0.0, 1e-6, 1e-4}) {
    noise.drift_per_second = drift * sensors::kStandardGravity;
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

TEST(Calibration, RingDownOfAMountIsRecovered) {
  for (const auto& [fn, zeta] : {std::pair{40.0, 0.05}, std::pair{80.0, 0.02}, std::pair{25.0, 0.1}}) {
    SCOPED_TRACE("f_n " + std::to_string(fn) + " Hz, zeta " + std::to_string(zeta));
    rig::MountSpec ms{fn, zeta, 0.4};
    rig::MountModel mount(ms);
    // A 0.05 kg load step at 1 s, as a pour ends, sampled at 8 x 2000 Hz.
    const double dt = 1.0 / (8 * kRate), step = 0.05 * sensors::kStandardGravity;
    std::vector<double> half;
    for (int i = 0; i < static_cast<int>(3.0 / dt); ++i) half.push_back(0.5 * mount.advance(i * dt >= 1.0 ? step : 0.0, dt));
    sensors::NoiseSpec quiet;
    quiet.sigma = 2e-5 * sensors::kStandardGravity;
    const auto g1 = gauge_record(half, quiet, 5), g2 = gauge_record(half, quiet, 6);
    std::vector<double> path(g1.value.size());
    for (std::size_t i = 0; i < path.size(); ++i) path[i] = g1.value[i] + g2.value[i];
    const sensors::RingDown rd = sensors::estimate_ring_down(path, static_cast<std::size_t>(1.0 * kRate), path.size(), kRate, 3e-5);
    std::printf("  f_n %.0f Hz, zeta %.3f: found %.2f Hz, zeta %.4f\n", fn, zeta, rd.frequency_hz, rd.damping_ratio);
    ASSERT_TRUE(rd.found);
    EXPECT_NEAR(rd.frequency_hz, fn, 0.1 * fn);
    EXPECT_NEAR(rd.damping_ratio, zeta, 0.1 * zeta);
  }
}

}  // namespace
