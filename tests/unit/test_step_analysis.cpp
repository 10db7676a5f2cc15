// The lab's step processing (sensors/step_analysis): on a synthetic record
// with known pours, plateaus, ring-down and noise, the detector finds every
// step, ends each window before the next pour, and recovers the plateau means
// within the bound the noise sets; the same through an LVM file with roles
// read from the channel names; records with no step are refused.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <unistd.h>

#include "common/random.hpp"

#include "common/units.hpp"
#include "sensors/step_analysis.hpp"
#include "sensors/strain_gauge.hpp"

namespace {

struct Synthetic {
  sensors::LoadRecord record;
  std::vector<double> starts, wall_level, base_level;  // per step: true pour start and plateaus, kg
  double sigma = 0.0;                                  // white noise per path, kg
};

// Pre-record 2 s, then `steps` pours of m_s over 1 s every `period` s; the
// wall plateau alternates around zero and grows (a reverse-Janssen-like
// curve); after each pour both paths ring down at 12 Hz with 0.3 s decay.
Synthetic make_record(int steps, double period, double m_s, double sigma, std::uint64_t seed) {
  Synthetic s;
  s.sigma = sigma;
  const double rate = 2000.0, pre = 2.0;
  const std::size_t n = static_cast<std::size_t>((pre + steps * period) * rate);
  s.record.rate = rate;
  s.record.source = "synthetic";
  s.record.wall.assign(n, 0.0);
  s.record.base.assign(n, 0.0);
  for (int k = 0; k < steps; ++k) {
    s.starts.push_back(pre + k * period);
    s.wall_level.push_back(0.004 * std::sin(0.9 * (k + 1)) * (k + 1) / steps);
    s.base_level.push_back((k + 1) * m_s + s.wall_level.back());
  }
  common::Xoshiro256 rng(seed);
  for (std::size_t i = 0; i < n; ++i) {
    const double t = i / rate;
    double wall = 0.0, base = 0.0;
    for (int k = 0; k < steps; ++k) {
      const double t0 = s.starts[k];
      if (t < t0) break;
      const double prev_w = k ? s.wall_level[k - 1] : 0.0, prev_b = k ? s.base_level[k - 1] : 0.0;
      const double ramp = std::min(1.0, (t - t0) / 1.0);
      wall = prev_w + ramp * (s.wall_level[k] - prev_w);
      base = prev_b + ramp * (s.base_level[k] - prev_b);
      if (t > t0 + 1.0) {
        const double ring = 0.2 * m_s * std::exp(-(t - t0 - 1.0) / 0.3) * std::sin(2 * M_PI * 12.0 * (t - t0 - 1.0));
        wall += 0.3 * ring;
        base += ring;
      }
    }
    s.record.wall[i] = wall + sigma * rng.normal();
    s.record.base[i] = base + sigma * rng.normal();
  }
  return s;
}

TEST(StepAnalysis, FindsEveryStepAndRecoversThePlateaus) {
  const double m_s = 0.05, sigma = 0.001, averaging = 2.0;
  const Synthetic s = make_record(8, 6.0, m_s, sigma, 7);
  sensors::StepDetection d;
  d.step_mass_kg = m_s;
  d.averaging_s = averaging;
  d.expected_window_s = 6.0;
  const auto steps = sensors::analyse_steps(s.record, d);
  ASSERT_EQ(steps.size(), 8u);
  // White noise: the window mean's standard error is sigma / sqrt(samples).
  const double se = sigma / std::sqrt(averaging * s.record.rate);
  for (std::size_t k = 0; k < steps.size(); ++k) {
    SCOPED_TRACE("step " + std::to_string(k + 1));
    // The start is found before the first grain's load shows, within 0.2 s.
    EXPECT_LE(steps[k].start, s.starts[k] + 0.05);
    EXPECT_GT(steps[k].start, s.starts[k] - 0.2);
    if (k + 1 < steps.size()) {
      EXPECT_LE(steps[k].end, s.starts[k + 1] + 0.05);  // the window ends before the next pour
    }
    EXPECT_NEAR(steps[k].wall_mean, s.wall_level[k], 5.0 * se);
    EXPECT_NEAR(steps[k].base_mean, s.base_level[k], 5.0 * se);
    EXPECT_NEAR(steps[k].wall_sd, sigma, 0.05 * sigma);
    EXPECT_NEAR(steps[k].loaded_mass, (k + 1) * m_s, 1e-12);
    EXPECT_TRUE(steps[k].note.empty()) << steps[k].note;
  }
}

TEST(StepAnalysis, GivenStartTimesAndAnLvmFileWithNamedChannels) {
  const double m_s = 0.05;
  const Synthetic s = make_record(3, 6.0, m_s, 0.0005, 11);
  // As the lab writes it: two gauges per path, half the load each.
  formats::LvmTable t;
  t.names = {"wall gauge 1", "wall gauge 2", "base gauge 1", "base gauge 2"};
  t.units = {"kg", "kg", "kg", "kg"};
  t.rate_hz = s.record.rate;
  t.columns.resize(4);
  for (std::size_t i = 0; i < s.record.wall.size(); ++i) {
    t.columns[0].push_back(0.5 * s.record.wall[i]);
    t.columns[1].push_back(0.5 * s.record.wall[i]);
    t.columns[2].push_back(0.5 * s.record.base[i]);
    t.columns[3].push_back(0.5 * s.record.base[i]);
  }
  const std::string file = (std::filesystem::temp_directory_path() / ("rig_steps_" + std::to_string(::getpid()) + ".lvm")).string();
  formats::write_lvm(file, t, formats::LvmWriteOptions{});
  const sensors::LoadRecord r = sensors::read_load_record(file, {});
  ASSERT_EQ(r.wall.size(), s.record.wall.size());
  EXPECT_NEAR(r.wall[5000], s.record.wall[5000], 2e-6);  // LabVIEW's 6 decimals
  // The same in newtons: the header's unit converts it (no --scale needed).
  for (auto& col : t.columns)
    for (double& v : col) v *= common::kGravity;
  t.units = {"N", "N", "Newtons", "N"};
  formats::write_lvm(file, t, formats::LvmWriteOptions{});
  const sensors::LoadRecord rn = sensors::read_load_record(file, {});
  t.units = {"N", "N", "psi", "N"};
  formats::write_lvm(file, t, formats::LvmWriteOptions{});
  EXPECT_THROW((void)sensors::read_load_record(file, {}), formats::LvmError);  // a unit it cannot convert
  std::filesystem::remove(file);
  EXPECT_NEAR(rn.wall[5000], r.wall[5000], 2e-6);
  EXPECT_NEAR(rn.base[5000], r.base[5000], 2e-6);
  sensors::StepDetection d;
  d.step_mass_kg = m_s;
  d.averaging_s = 2.0;
  d.starts = s.starts;
  const auto steps = sensors::analyse_steps(r, d);
  ASSERT_EQ(steps.size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) EXPECT_NEAR(steps[k].wall_mean, s.wall_level[k], 5e-5);
}

TEST(StepAnalysis, RefusesARecordWithoutSteps) {
  Synthetic s = make_record(0, 6.0, 0.05, 0.001, 3);
  sensors::StepDetection d;
  d.step_mass_kg = 0.05;
  try {
    (void)sensors::analyse_steps(s.record, d);
    ADD_FAILURE() << "accepted";
  } catch (const formats::LvmError& e) {
    EXPECT_NE(std::string(e.what()).find("no filling step"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)sensors::roles_from_names({"Excitation", "Response"}, "x.lvm"), formats::LvmError);
}

}  // namespace
