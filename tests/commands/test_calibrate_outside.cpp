// rig calibrate on a lab-style log made outside the emulator's chain
// (bench/calibrate/outside_log.py: four gauges, three pours, mounts as damped
// oscillators rung by Poisson trains of landing grains, white noise and
// mains, a LabVIEW file with decimal commas). What it reports must be the
// truth within 5 % in frequency and 35 % in damping, or "not determined".
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <regex>
#include <string>
#include <tuple>

#include "../command_support.hpp"

namespace {

namespace fs = std::filesystem;

struct PathResult {
  bool determined = false;
  double hz = 0.0, zeta = 0.0, hz_se = 0.0, zeta_se = 0.0;
};

// The "mount ring-down F +- .. Hz, damping ratio Z" line of one path's block.
PathResult ring_of(const std::string& text, const std::string& path) {
  const std::size_t at = text.find(path + " path:");
  if (at == std::string::npos) return {};
  const std::size_t next = text.find(" path:", at + path.size() + 6);
  const std::string block = text.substr(at, next == std::string::npos ? std::string::npos : next - at);
  std::smatch m;
  if (!std::regex_search(block, m,
                         std::regex(R"(mount ring-down ([0-9.]+) \+- ([0-9.e-]+) Hz, damping ratio ([0-9.]+) \+- ([0-9.e-]+))")))
    return {};
  return {true, std::stod(m[1]), std::stod(m[3]), std::stod(m[2]), std::stod(m[4])};
}

rigtest::CommandResult calibrate_outside(const fs::path& dir, const std::string& options) {
  fs::create_directories(dir);
  const std::string log = (dir / "outside.lvm").string();
  const auto made = rigtest::run_command("/usr/bin/python3 " + std::string(RIG_SOURCE_DIR) +
                                         "/bench/calibrate/outside_log.py " + log + " " + options);
  EXPECT_EQ(made.status, 0) << made.text;
  return rigtest::run_rig("calibrate " + log + " --step-mass 0.05 --step-seconds 25 -o " + (dir / "c.yaml").string());
}

}  // namespace

// The base rings about 6-10x its noise after each pour: found (the case a
// lab reported as "no ring-down stood out"); the wall's, weaker and longer,
// is found or said to be not determined, never wrong.
TEST(CalibrateOutsideLog, FindsTheBaseRingAndIsNeverWrongOnTheWall) {
  const fs::path dir = fs::temp_directory_path() / "rig_calibrate_outside";
  const auto r = calibrate_outside(dir, "--ring 10 --seed 1");
  ASSERT_EQ(r.status, 0) << r.text;
  const PathResult base = ring_of(r.text, "base"), wall = ring_of(r.text, "wall");
  ASSERT_TRUE(base.determined) << r.text;
  EXPECT_NEAR(base.hz, 80.0, 0.05 * 80.0) << r.text;
  EXPECT_NEAR(base.zeta, 0.05, 0.35 * 0.05) << r.text;
  if (wall.determined) {
    EXPECT_NEAR(wall.hz, 50.8, 0.05 * 50.8) << r.text;
    EXPECT_NEAR(wall.zeta, 0.03, 0.35 * 0.03) << r.text;
  } else {
    EXPECT_NE(r.text.find("natural_frequency: not determined ("), std::string::npos) << r.text;
  }
  // No drift: the quiet stretch ends before the first grains land.
  EXPECT_EQ(r.text.find("significant, written\n"), std::string::npos) << r.text;
  fs::remove_all(dir);
}

// Rings of 25x the noise on both paths: both found.
TEST(CalibrateOutsideLog, FindsBothRingsWhenTheyStandWellOut) {
  const fs::path dir = fs::temp_directory_path() / "rig_calibrate_outside_strong";
  const auto r = calibrate_outside(dir, "--ring 25 --seed 1");
  ASSERT_EQ(r.status, 0) << r.text;
  for (const auto& [path, hz, zeta] : {std::tuple{"base", 80.0, 0.05}, std::tuple{"wall", 50.8, 0.03}}) {
    const PathResult p = ring_of(r.text, path);
    ASSERT_TRUE(p.determined) << path << "\n" << r.text;
    EXPECT_NEAR(p.hz, hz, 0.05 * hz) << path;
    EXPECT_NEAR(p.zeta, zeta, 0.35 * zeta) << path;
  }
  fs::remove_all(dir);
}

// Coverage on logs made outside the chain: three mounts (tube and base), three
// seeds each, rings of 20x one gauge's noise. Every reported value is within
// 5 % in frequency and 35 % in damping, and the stated errors cover the truth
// about as often as they claim: the RMS of (found - true) / SE lies within a
// factor 1.5 of 1 (0.8-0.9 measured over 4 seeds; a sample of about 15
// values moves it by about 20 %).
TEST(CalibrateOutsideLog, StatedErrorsCoverTheTruth) {
  struct Mount {
    double base_hz, base_zeta, wall_hz, wall_zeta;
  };
  const Mount mounts[] = {{80, 0.05, 50.8, 0.03}, {40, 0.02, 30, 0.02}, {120, 0.03, 60, 0.05}};
  double z2_hz = 0.0, z2_zeta = 0.0;
  int determined = 0, base_determined = 0, logs = 0;
  for (const Mount& m : mounts)
    for (int seed = 1; seed <= 3; ++seed) {
      const fs::path dir = fs::temp_directory_path() / "rig_calibrate_coverage";
      char opts[200];
      std::snprintf(opts, sizeof opts, "--ring 20 --seed %d --base-hz %g --base-zeta %g --wall-hz %g --wall-zeta %g", seed,
                    m.base_hz, m.base_zeta, m.wall_hz, m.wall_zeta);
      const auto r = calibrate_outside(dir, opts);
      ASSERT_EQ(r.status, 0) << r.text;
      ++logs;
      for (const auto& [path, hz, zeta] : {std::tuple{"base", m.base_hz, m.base_zeta}, std::tuple{"wall", m.wall_hz, m.wall_zeta}}) {
        const PathResult p = ring_of(r.text, path);
        if (!p.determined) {
          EXPECT_NE(r.text.find("natural_frequency: not determined ("), std::string::npos) << r.text;
          continue;
        }
        ++determined;
        base_determined += std::string(path) == "base";
        EXPECT_NEAR(p.hz, hz, 0.05 * hz) << opts << " " << path;
        EXPECT_NEAR(p.zeta, zeta, 0.35 * zeta) << opts << " " << path;
        z2_hz += std::pow((p.hz - hz) / p.hz_se, 2);
        z2_zeta += std::pow((p.zeta - zeta) / p.zeta_se, 2);
      }
      fs::remove_all(dir);
    }
  EXPECT_EQ(base_determined, logs);
  ASSERT_GE(determined, 12);
  const double rms_hz = std::sqrt(z2_hz / determined), rms_zeta = std::sqrt(z2_zeta / determined);
  EXPECT_GT(rms_hz, 1.0 / 1.5) << "frequency errors overstated";
  EXPECT_LT(rms_hz, 1.5) << "frequency errors understated";
  EXPECT_GT(rms_zeta, 1.0 / 1.5) << "damping errors overstated";
  EXPECT_LT(rms_zeta, 1.5) << "damping errors understated";
  std::printf("coverage: %d of %d path logs determined, RMS z %.2f (frequency), %.2f (damping)\n", determined, 2 * logs,
              rms_hz, rms_zeta);
}
