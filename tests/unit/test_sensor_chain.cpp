// The strain-gauge chain: noise statistics, spectra, the anti-aliasing filter,
// the ADC, taring and the recovery of a constant load.
#include <gtest/gtest.h>

#include <cmath>

#include "common/units.hpp"
#include "sensors/signal.hpp"
#include "sensors/strain_gauge.hpp"

using namespace sensors;

namespace {

constexpr double kRate = 2000.0;

GaugeSpec gauge(double sigma_kg) {
  GaugeSpec g;
  g.name = "test";
  g.noise.sigma = sigma_kg * common::kGravity;
  return g;
}

GaugeRecord acquire_constant(const GaugeSpec& g, double load_n, double seconds, std::uint64_t seed) {
  FilterSpec f;
  std::vector<double> load(static_cast<std::size_t>(seconds * kRate * f.oversampling), load_n);
  Xoshiro256 rng = Xoshiro256::stream(seed, 0, 0);
  return acquire_gauge(g, f, kRate, load, rng, 1.0);
}

TEST(SensorChain, UnloadedNoiseMatchesTheConfiguredResolution) {
  for (double res : {0.001, 0.0023}) {  // the paper's wall and base resolutions, kg
    const auto r = acquire_constant(gauge(res), 0.0, 60.0, 11);
    const double sd = standard_deviation(r.value);
    std::printf("configured %.4f kg, measured std %.5f kg\n", res, sd);
    EXPECT_NEAR(sd, res, 0.05 * res);
    EXPECT_EQ(r.clipped, 0u);
  }
}

TEST(SensorChain, WhiteAndOneOverFNoiseShowTheirSlopes) {
  GaugeSpec g = gauge(0.001);
  g.noise.hum_share = 0.0;
  g.noise.pink_share = 0.0;
  const auto white = acquire_constant(g, 0.0, 120.0, 3);
  const Spectrum sw = welch_psd(white.value, kRate, 8192);
  const double slope_w = log_log_slope(sw, 1.0, 800.0);
  g.noise.white_share = 0.0;
  g.noise.pink_share = 1.0;
  const auto pink = acquire_constant(g, 0.0, 120.0, 4);
  const Spectrum sp = welch_psd(pink.value, kRate, 8192);
  const double slope_p = log_log_slope(sp, 0.5, 500.0);
  std::printf("PSD slopes: white %.3f (0), 1/f %.3f (-1)\n", slope_w, slope_p);
  EXPECT_NEAR(slope_w, 0.0, 0.05);
  EXPECT_NEAR(slope_p, -1.0, 0.1);
  // White level: sigma^2 spread over 0..fs/2.
  double level = 0.0;
  int n = 0;
  for (std::size_t k = 0; k < sw.frequency.size(); ++k)
    if (sw.frequency[k] > 10 && sw.frequency[k] < 800) { level += sw.density[k]; ++n; }
  EXPECT_NEAR(level / n, 0.001 * 0.001 / (kRate / 2), 0.1 * 0.001 * 0.001 / (kRate / 2));
}

// The converter's white noise passes the module's filter: flat to the
// passband edge (0.45 fs), then falling with the filter's power response
// folded at fs/2, -3 dB at fs/2 (|H(fs/2)|^2 + its image). The Welch density of
// a 120 s white-only record follows |H(f)|^2 + |H(fs - f)|^2 within 0.5 dB
// from 100 to 990 Hz, and its variance is still sigma^2.
TEST(SensorChain, WhiteNoiseIsShapedByTheAntiAliasingFilter) {
  GaugeSpec g = gauge(0.001);
  g.noise.hum_share = 0.0;
  g.noise.pink_share = 0.0;
  const auto r = acquire_constant(g, 0.0, 120.0, 21);
  const Spectrum s = welch_psd(r.value, kRate, 4096);
  FilterSpec f;
  const AntiAliasing aa = anti_aliasing(f, kRate);
  const double fs_os = kRate * f.oversampling;
  auto folded = [&](double hz) {
    const double a = fir_gain(aa.taps, fs_os, hz) / aa.dc_gain, b = fir_gain(aa.taps, fs_os, kRate - hz) / aa.dc_gain;
    return a * a + b * b;
  };
  // The passband level that keeps the variance at sigma^2.
  const double level = 0.001 * 0.001 / aa.noise_bandwidth(kRate);
  for (double lo : {100.0, 500.0, 850.0, 900.0, 940.0, 960.0, 975.0, 985.0}) {
    const double hi = lo + (lo < 900 ? 50.0 : 5.0);
    double d = 0.0, m = 0.0;
    int n = 0;
    for (std::size_t k = 0; k < s.frequency.size(); ++k)
      if (s.frequency[k] >= lo && s.frequency[k] <= hi) { d += s.density[k]; m += level * folded(s.frequency[k]); ++n; }
    const double db = 10.0 * std::log10(d / m), model_db = 10.0 * std::log10(m / n / level);
    std::printf("  %4.0f-%4.0f Hz: model %+.2f dB, measured - model %+.2f dB\n", lo, hi, model_db, db);
    EXPECT_NEAR(db, 0.0, 0.5) << lo;
  }
  EXPECT_NEAR(10.0 * std::log10(folded(kRate / 2)), -3.0, 0.3);
  EXPECT_NEAR(standard_deviation(r.value), 0.001, 0.02 * 0.001);
}

TEST(SensorChain, AntiAliasingFilterMeetsTheModuleSpecification) {
  FilterSpec f;
  const auto taps = anti_aliasing_taps(f, kRate);
  const double os = kRate * f.oversampling;
  const double at_pass = fir_gain(taps, os, 0.45 * kRate), at_stop = fir_gain(taps, os, 0.55 * kRate),
               at_nyquist = fir_gain(taps, os, 0.5 * kRate);
  std::printf("gain at 0.45 fs %.6f, 0.5 fs %.3e, 0.55 fs %.3e (%zu taps)\n", at_pass, at_nyquist, at_stop, taps.size());
  EXPECT_NEAR(at_pass, 1.0, 1e-3);
  EXPECT_LT(20 * std::log10(at_stop), -100.0 + 0.5);
  for (double fr = 0.55; fr < 4.0; fr += 0.0137) EXPECT_LT(20 * std::log10(fir_gain(taps, os, fr * kRate)), -99.5) << fr;
  EXPECT_LT(at_nyquist, 0.7);  // the transition band straddles Nyquist
  // A tone above Nyquist (1.3 kHz) must not alias into the record.
  GaugeSpec g = gauge(0.0);
  std::vector<double> load(static_cast<std::size_t>(10 * os));
  for (std::size_t k = 0; k < load.size(); ++k) load[k] = 5.0 * std::sin(2 * M_PI * 1300.0 * k / os);
  Xoshiro256 rng(1);
  const auto rec = acquire_gauge(g, f, kRate, load, rng, 0.0);
  EXPECT_LT(standard_deviation(rec.value, 200), 1e-5 * 5.0 / common::kGravity);
}

TEST(SensorChain, ModuleDelayIsTheSpecifiedInputDelay) {
  FilterSpec f;
  GaugeSpec g = gauge(0.0);
  g.noise.offset_sigma = 0.0;
  const double os = kRate * f.oversampling;
  std::vector<double> load(static_cast<std::size_t>(1.0 * os), 0.0);
  for (std::size_t k = static_cast<std::size_t>(0.5 * os); k < load.size(); ++k) load[k] = 10.0;  // step at 0.5 s
  Xoshiro256 rng(1);
  const auto rec = acquire_gauge(g, f, kRate, load, rng, 0.0);
  std::size_t k = 0;
  while (rec.value[k] < 0.5 * 10.0 / common::kGravity) ++k;
  const double delay = k / kRate - 0.5;
  EXPECT_NEAR(delay, 38.4 / kRate + 4.5e-6, 1.0 / kRate);
}

TEST(SensorChain, AdcQuantisesToItsStepAndFlagsClipping) {
  GaugeSpec g = gauge(0.0);
  g.noise.offset_sigma = 0.0;
  const double lsb_kg = g.adc.lsb() / g.bridge.volts_per_newton() / common::kGravity;
  const auto r = acquire_constant(g, 1.2345, 0.5, 1);
  // Constant load: one code, the value is that code times the step.
  EXPECT_EQ(r.code[500], r.code[900]);
  EXPECT_NEAR(r.code[500] * lsb_kg, 1.2345 / common::kGravity, 0.5 * lsb_kg);
  EXPECT_EQ(r.clipped, 0u);
  // Full scale: range / (V per N). Beyond it the ADC clips and says so.
  const double full_scale_n = g.adc.range / g.bridge.volts_per_newton();
  const auto c = acquire_constant(g, 1.5 * full_scale_n, 0.5, 1);
  EXPECT_GT(c.clipped, 900u);
  EXPECT_EQ(c.code[500], (1 << 23) - 1);
}

// A constant load on a noisy, offset channel tared over its first second: the
// mean of the last 20 s recovers it within 3 standard errors of the noise:
// white noise over both windows, sigma_w^2 (1/N_window + 1/N_tare), and the 1/f
// noise below 1 Hz (its share ln(T / 1 s) / ln(T fs / 2) of the 1/f variance),
// counted for both windows.
TEST(SensorChain, TwentySecondMeanRecoversAConstantLoad) {
  const double res = 0.001, load_kg = 0.05;
  GaugeSpec g = gauge(res);
  FilterSpec f;
  const double seconds = 80.0;
  std::vector<double> load(static_cast<std::size_t>(seconds * kRate * f.oversampling), 0.0);
  for (std::size_t k = static_cast<std::size_t>(5 * kRate * f.oversampling); k < load.size(); ++k)
    load[k] = load_kg * common::kGravity;
  const double pink_var = res * res * g.noise.pink_share, white_var = res * res * g.noise.white_share;
  const double n = 20 * kRate, n_tare = 1 * kRate;
  const double pink_low = 2.0 * pink_var * std::log(seconds / 1.0) / std::log(seconds * kRate / 2);
  const double bound = 3.0 * std::sqrt(white_var * (1 / n + 1 / n_tare) + pink_low);
  int worst_seed = 0;
  double worst = 0.0;
  for (int seed = 1; seed <= 10; ++seed) {
    Xoshiro256 rng = Xoshiro256::stream(seed, 0, 0);
    const auto r = acquire_gauge(g, f, kRate, load, rng, 1.0);
    const double m = mean(r.value, static_cast<std::size_t>((seconds - 20) * kRate));
    if (std::fabs(m - load_kg) > worst) { worst = std::fabs(m - load_kg); worst_seed = seed; }
  }
  std::printf("20 s mean: worst error %.2e kg over 10 seeds (bound %.2e kg)\n", worst, bound);
  EXPECT_LT(worst, bound) << "seed " << worst_seed;
}

TEST(SensorChain, SameSeedSameRecord) {
  const auto a = acquire_constant(gauge(0.001), 1.0, 2.0, 42), b = acquire_constant(gauge(0.001), 1.0, 2.0, 42),
             c = acquire_constant(gauge(0.001), 1.0, 2.0, 43);
  EXPECT_EQ(a.code, b.code);
  EXPECT_NE(a.code, c.code);
}

}  // namespace
