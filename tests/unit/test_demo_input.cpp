// rig demo refuses what it cannot show: an unknown preset (listing the
// presets), a scene too large for a demo (naming rig run), two presets with
// --serve; each with a message and exit status 2, before anything runs.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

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
  const auto o = run(std::string(RIG_SOURCE_DIR) + "/examples/reference.yaml --out /tmp/rig_demo_never");
  EXPECT_EQ(o.status, 2) << o.output;
  EXPECT_NE(o.output.find("too large for a demo"), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("rig run " + std::string(RIG_SOURCE_DIR) + "/examples/reference.yaml"), std::string::npos) << o.output;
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
