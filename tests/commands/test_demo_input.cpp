// rig demo refuses what it cannot show: an unknown preset (listing the
// presets), a scene too large for a demo (naming rig run), two presets with
// --serve; each with a message and exit status 2, before anything runs.
#include <gtest/gtest.h>

#include "../command_support.hpp"
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <vector>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <chrono>
#include <csignal>
#include <cstdio>

namespace fs = std::filesystem;

namespace {

struct Outcome {
  int status;
  std::string output;
};

Outcome run(const std::string& args) {
  const fs::path out = fs::temp_directory_path() / ("rig_test_demo_" + std::to_string(getpid()) + ".txt");
  const int rc = std::system((std::string(RIG_BINARY) + " demo " + args + " > " + out.string() + " 2>&1").c_str());
  std::ifstream f(out);
  std::stringstream ss;
  ss << f.rdbuf();
  fs::remove(out);
  return {WEXITSTATUS(rc), ss.str()};
}

}  // namespace

TEST(DemoInput, AnUnknownPresetIsRefusedWithThePresetsListed) {
  const auto o = run("no_such_preset --out /tmp/rig_demo_never");
  EXPECT_EQ(o.status, 2) << o.output;
  EXPECT_NE(o.output.find("'no_such_preset' is neither a file nor a preset"), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("high_pour, low_pour, radial_release"), std::string::npos) << o.output;
  EXPECT_FALSE(fs::exists("/tmp/rig_demo_never/demo.html"));
}

TEST(DemoInput, ASceneTooLargeForADemoPointsToRigRun) {
  // The paper's reference: 10 steps of 597 grains, hours on one core.
  const auto o = run(std::string(RIG_SOURCE_DIR) + "/examples/simulation/reference.yaml --out /tmp/rig_demo_never");
  EXPECT_EQ(o.status, 2) << o.output;
  EXPECT_NE(o.output.find("too large for a demo"), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("rig run " + std::string(RIG_SOURCE_DIR) + "/examples/simulation/reference.yaml"), std::string::npos) << o.output;
}

TEST(DemoInput, AMalformedSceneIsRefusedWithItsLineAndKey) {
  const fs::path f = fs::temp_directory_path() / ("rig_test_demo_bad_" + std::to_string(getpid()) + ".yaml");
  std::ifstream in(std::string(RIG_TEST_DATA) + "/demo/tiny_demo.yaml");
  std::stringstream text;
  text << in.rdbuf();
  std::string yaml = text.str();
  const auto at = yaml.find("flux: 0.01");
  ASSERT_NE(at, std::string::npos);
  yaml.replace(at, 10, "flux: -1");
  std::ofstream(f) << yaml;
  const int line = 1 + static_cast<int>(std::count(yaml.begin(), yaml.begin() + static_cast<long>(at), '\n'));
  const auto o = run(f.string());
  EXPECT_EQ(o.status, 2) << o.output;
  EXPECT_NE(o.output.find(f.filename().string() + ":" + std::to_string(line)), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("protocol.flux"), std::string::npos) << o.output;
  fs::remove(f);
}

TEST(DemoInput, ServeTakesOnePreset) {
  const auto o = run("high_pour low_pour --serve");
  EXPECT_EQ(o.status, 2) << o.output;
  EXPECT_NE(o.output.find("give one preset"), std::string::npos) << o.output;
}

// The page shows the realization rig run makes of the same file on one
// thread: the same step values to every printed digit.
TEST(DemoInput, ThePageHoldsTheRunOfRigRun) {
  const std::string scene = std::string(RIG_TEST_DATA) + "/demo/tiny_demo.yaml";
  const fs::path d = fs::temp_directory_path() / ("rig_test_demo_same_" + std::to_string(getpid()));
  fs::remove_all(d);
  ASSERT_EQ(run(scene + " -q --out " + (d / "demo").string()).status, 0);
  ASSERT_EQ(std::system((std::string(RIG_BINARY) + " run " + scene + " -j1 -q --out " + (d / "run").string() + " > /dev/null").c_str()), 0);
  std::ifstream page(d / "demo" / "demo.html");
  std::stringstream ps;
  ps << page.rdbuf();
  const std::string html = ps.str();
  std::ifstream steps(d / "run" / "steps.csv");
  std::string line;
  std::getline(steps, line);  // header: dem_wall_force_kg is column 10, loaded_mass_kg column 3
  int rows = 0;
  std::size_t at = 0;
  while (std::getline(steps, line)) {
    std::vector<std::string> c;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ',');) c.push_back(x);
    at = html.find("\"dem_wall\":", at);
    ASSERT_NE(at, std::string::npos);
    const double page_value = std::stod(html.substr(at + 11, 30));
    EXPECT_NEAR(page_value, std::stod(c.at(9)), 1e-9 * std::max(1e-6, std::abs(std::stod(c.at(9))))) << "step " << c.at(1);
    ++at;
    ++rows;
  }
  EXPECT_EQ(rows, 2);
  fs::remove_all(d);
}

namespace {

// A second `rig demo --serve` on a port one already serves is refused (exit
// 2, the port named), not started beside it to take half the requests.
TEST(DemoInput, ABusyPortIsRefused) {
  const int port = 20000 + static_cast<int>(getpid() % 20000);
  const fs::path log = fs::temp_directory_path() / ("rig_test_serve_" + std::to_string(getpid()) + ".txt");
  const pid_t first = fork();
  ASSERT_GE(first, 0);
  if (first == 0) {
    const std::string p = std::to_string(port), out = (fs::temp_directory_path() / ("rig_serve_out_" + std::to_string(getpid()))).string();
    freopen(log.c_str(), "w", stdout);
    const std::string scene = std::string(RIG_TEST_DATA) + "/demo/tiny_demo.yaml";
    execl(RIG_BINARY, RIG_BINARY, "demo", scene.c_str(), "--serve", "--port", p.c_str(), "--out", out.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  // Until the first one says it serves (it first runs its preset: seconds).
  bool serving = false;
  for (int i = 0; i < 600 && !serving; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    std::ifstream f(log);
    std::stringstream ss;
    ss << f.rdbuf();
    serving = ss.str().find("serving") != std::string::npos;
  }
  ASSERT_TRUE(serving);
  const auto o = run(std::string(RIG_TEST_DATA) + "/demo/tiny_demo.yaml --serve --port " + std::to_string(port) +
                     " --out /tmp/rig_demo_never_served");
  kill(first, SIGTERM);
  int st = 0;
  waitpid(first, &st, 0);
  EXPECT_EQ(o.status, 2) << o.output;
  EXPECT_NE(o.output.find("port " + std::to_string(port)), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("in use"), std::string::npos) << o.output;
  fs::remove(log);
}

}  // namespace

namespace {

std::string run_output(const std::string& args) { return rigtest::run_rig(args).text; }

// A step that pours less than 98 % of its grains says so: the low pour from
// a point 1 cm above the surface, whose heap soon reaches the release point,
// pours about half. (That every preset pours its mass:
// DemoDocs.TheTableIsWhatTheBinaryPrints.)
TEST(DemoInput, AShortPourIsNamed) {
  const std::string dir = (fs::temp_directory_path() / ("rig_test_pour_" + std::to_string(getpid()))).string();
  const std::string point = run_output("run " + std::string(RIG_SOURCE_DIR) +
                                       "/examples/demo/low_pour.yaml --set hopper.release_radius=0 --set protocol.steps=1 "
                                       "--set protocol.pour_height_above_surface=0.01 -q --force --out " + dir);
  EXPECT_NE(point.find("warning: realization 1 step 1: only "), std::string::npos) << point;
  EXPECT_NE(point.find("of 147 grains poured"), std::string::npos) << point;
  fs::remove_all(dir);
}

}  // namespace
