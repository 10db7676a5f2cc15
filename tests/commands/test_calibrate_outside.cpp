// rig calibrate on a lab-style log made outside the emulator's chain
// (bench/calibrate/outside_log.py: four gauges, three pours, mounts as damped
// oscillators rung by Poisson trains of landing grains, white noise and
// mains, a LabVIEW file with decimal commas). What it reports must be the
// truth within 5 % in frequency and 35 % in damping, or "not determined".
#include <gtest/gtest.h>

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
  double hz = 0.0, zeta = 0.0;
};

// The "mount ring-down F +- .. Hz, damping ratio Z" line of one path's block.
PathResult ring_of(const std::string& text, const std::string& path) {
  const std::size_t at = text.find(path + " path:");
  if (at == std::string::npos) return {};
  const std::size_t next = text.find(" path:", at + path.size() + 6);
  const std::string block = text.substr(at, next == std::string::npos ? std::string::npos : next - at);
  std::smatch m;
  if (!std::regex_search(block, m, std::regex(R"(mount ring-down ([0-9.]+) \+- [0-9.e-]+ Hz, damping ratio ([0-9.]+))")))
    return {};
  return {true, std::stod(m[1]), std::stod(m[2])};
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
