// The mount model and the load-path sample clock.
#include <gtest/gtest.h>

#include <cmath>

#include "rig/load_path.hpp"
#include "rig/mount.hpp"

namespace {

// An impulse rings at f_d = f_n sqrt(1 - zeta^2) and decays by exp(-zeta w t):
// frequency from the zero crossings, damping from the logarithmic decrement
// of successive peaks, both within 1%, for a DEM-sized and a coarse step.
TEST(Mount, ImpulseRingsAtTheNaturalFrequencyAndDecaysWithTheDampingRatio) {
  for (double dt : {5e-7, 1e-4}) {
    rig::MountSpec spec;
    spec.natural_frequency = 40.0;
    spec.damping_ratio = 0.05;
    rig::MountModel m(spec);
    m.advance(1000.0, 1e-3);  // 1 N s impulse
    std::vector<double> peaks, crossings;
    double prev = m.reading(), prev2 = prev, t = 1e-3;
    for (long k = 0; t < 0.5; ++k) {
      const double x = m.advance(0.0, dt);
      t += dt;
      if (prev > prev2 && prev > x && prev > 0) peaks.push_back(prev);
      if (prev > 0 && x <= 0) crossings.push_back(t - dt * x / (x - prev));
      prev2 = prev;
      prev = x;
    }
    ASSERT_GE(crossings.size(), 10u);
    const double period = (crossings[9] - crossings[0]) / 9.0;
    const double fd = spec.natural_frequency * std::sqrt(1 - spec.damping_ratio * spec.damping_ratio);
    EXPECT_NEAR(1.0 / period, fd, 0.01 * fd) << "dt " << dt;
    ASSERT_GE(peaks.size(), 6u);
    const double delta = std::log(peaks[0] / peaks[5]) / 5.0;  // log decrement
    const double zeta = delta / std::sqrt(4 * M_PI * M_PI + delta * delta);
    EXPECT_NEAR(zeta, spec.damping_ratio, 0.01 * spec.damping_ratio) << "dt " << dt;
  }
}

TEST(Mount, StaticLoadIsReadExactly) {
  rig::MountModel m(rig::MountSpec{});
  for (int k = 0; k < 200000; ++k) m.advance(12.5, 1e-5);  // 2 s, many decay times
  EXPECT_NEAR(m.reading(), 12.5, 1e-9);
}

// The truth channel is the mean force per sample period, whatever the DEM step
// (here 7e-5 s, not commensurate with 1/2000 s); the base path flips the sign.
TEST(LoadPath, TruthIsTheSamplePeriodAverageOfTheForce) {
  rig::LoadPathSpec spec;
  spec.name = "base";
  spec.sign = -1.0;
  rig::LoadPathRecorder rec(spec, 2000.0, sensors::FilterSpec{});
  double t = 0.0;
  const double dt = 7e-5;
  while (t < 0.1) {
    const double f = -(1.0 + std::sin(2 * M_PI * 30.0 * (t + 0.5 * dt)));
    rec.add_dem_step(f, dt);
    t += dt;
  }
  const std::vector<double> truth = rec.truth();
  ASSERT_EQ(truth.size(), static_cast<std::size_t>(std::floor(t * 2000.0)));
  EXPECT_EQ(rec.mount_mean().size(), truth.size());
  EXPECT_EQ(rec.mount_filtered().size(), truth.size());
  for (std::size_t k = 0; k < truth.size(); ++k) {
    const double a = k / 2000.0, b = (k + 1) / 2000.0;
    const double exact = 1.0 + (std::cos(2 * M_PI * 30 * a) - std::cos(2 * M_PI * 30 * b)) / (2 * M_PI * 30 * (b - a));
    EXPECT_NEAR(truth[k], exact, 2e-3) << k;  // midpoint rule per DEM step
  }
}

// The recorder filters as the record grows and keeps only the filter's reach
// of the 16 kHz signal; its output must be the whole-record filter's, sample
// for sample, over a record many times the kept history (a load step and a
// 120 Hz component that the filter passes).
TEST(LoadPath, StreamingAntiAliasingEqualsTheWholeRecordFilter) {
  rig::LoadPathSpec spec;
  spec.name = "wall";
  const sensors::FilterSpec filter;
  rig::LoadPathRecorder rec(spec, 2000.0, filter);
  rig::MountModel mount(spec.mount);
  const double dt = 1.0 / (2000.0 * filter.oversampling);  // one DEM step per sub-period
  std::vector<double> oversampled;
  for (int k = 0; k < 4 * 16000; ++k) {
    const double t = k * dt;
    const double f = (t > 0.5 ? 3.0 : 0.0) + 0.2 * std::sin(2 * M_PI * 120.0 * t);
    const double before = mount.reading();
    oversampled.push_back(0.5 * (before + mount.advance(f, dt)));
    rec.add_dem_step(f, dt);
  }
  const std::vector<double> whole = sensors::anti_alias(rec.anti_aliasing(), oversampled);
  ASSERT_GT(oversampled.size(), 20 * rec.anti_aliasing().taps.size());
  const std::vector<double> filtered = rec.mount_filtered();
  ASSERT_EQ(filtered.size(), whole.size());
  // (to rounding: the recorder averages each sub-period as sum / duration)
  for (std::size_t m = 0; m < whole.size(); ++m) ASSERT_NEAR(filtered[m], whole[m], 1e-12) << m;
  // Unity gain at DC: long after the step the filtered load is the load.
  double mean = 0.0;
  for (std::size_t m = whole.size() - 2000; m < whole.size(); ++m) mean += filtered[m] / 2000.0;
  EXPECT_NEAR(mean, 3.0, 3e-3);
}

}  // namespace
