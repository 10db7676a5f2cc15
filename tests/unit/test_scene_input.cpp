// Scene files: the issue's example runs as written through `rig run`, and bad
// scenes are refused with file, line and key, a non-zero exit and no output.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "common/yaml_reader.hpp"
#include "sim/scene.hpp"

namespace fs = std::filesystem;

namespace {

const char* kExample = R"(# Head-on impact of a 4 mm glass bead on the steel base plate, no gravity
scene:
  duration: 2.0e-4            # s
  timestep: 1.0e-8            # s; omit it to use the automatic stable bound
  gravity: [0, 0, 0]          # m/s^2
materials:
  glass: {youngs_modulus: 10.0e9, poisson_ratio: 0.2, density: 2500}
  steel: {youngs_modulus: 200.0e9, poisson_ratio: 0.3, density: 7800}
  pmma:  {youngs_modulus: 3.0e9, poisson_ratio: 0.4, density: 1180}
interactions:
  - {between: [glass, glass], friction: 0.4, restitution: 0.9}
  - {between: [glass, steel], friction: 0.45, restitution: 0.8}
  - {between: [glass, pmma], friction: 0.3, restitution: 0.85}
walls:
  - {name: base, type: plane, point: [0, 0, 0], normal: [0, 0, 1], material: steel}
  - {name: tube, type: cylinder, point: [0, 0, 0], axis: [0, 0, 1], radius: 0.026, material: pmma}
particles:
  - {position: [0, 0, 0.0021], velocity: [0, 0, -1.0], angular_velocity: [0, 0, 0], radius: 0.002, material: glass}
output:
  trajectory_interval: 1.0e-7   # s
  wall_force_interval: 1.0e-7   # s
)";

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) s.replace(at, from.size(), to);
  return s;
}

std::string refusal(const std::string& text) {
  try {
    sim::load_scene_text(text, "bad.yaml");
  } catch (const common::InputError& e) {
    return e.what();
  }
  return "";
}

fs::path temp_dir(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("rig_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

int run_rig(const std::string& args, const fs::path& log) {
  const std::string cmd = std::string(RIG_BINARY) + " " + args + " >" + log.string() + " 2>&1";
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(SceneInput, ExampleSceneRunsAsWrittenAndRebounds) {
  const fs::path dir = temp_dir("example");
  { std::ofstream(dir / "scene.yaml") << kExample; }
  ASSERT_EQ(run_rig("run " + (dir / "scene.yaml").string() + " --out " + (dir / "out").string() + " -q -j 1",
                    dir / "log.txt"), 0) << slurp(dir / "log.txt");
  std::ifstream traj(dir / "out" / "trajectory.csv");
  std::string header, line, last;
  std::getline(traj, header);
  EXPECT_EQ(header, "time,id,x,y,z,vx,vy,vz,wx,wy,wz");
  int rows = 0;
  while (std::getline(traj, line)) { last = line; ++rows; }
  EXPECT_EQ(rows, 2000);  // every 1e-7 s over 2e-4 s
  // Final vz: rebound at e = 0.8 (glass-steel).
  std::vector<double> f;
  std::stringstream ls(last);
  for (std::string cell; std::getline(ls, cell, ',');) f.push_back(std::stod(cell));
  ASSERT_EQ(f.size(), 11u);
  EXPECT_NEAR(f[7], 0.8, 0.008);
  std::ifstream wf(dir / "out" / "wall_forces.csv");
  std::getline(wf, header);
  EXPECT_EQ(header.rfind("time,wall,fx,fy,fz", 0), 0u);
  fs::remove_all(dir);
}

struct BadCase { const char* from; const char* to; const char* expect_key; const char* expect_text; };

class BadScene : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadScene, IsRefusedWithFileLineAndKey) {
  const BadCase c = GetParam();
  const std::string msg = refusal(replace(kExample, c.from, c.to));
  ASSERT_FALSE(msg.empty()) << "accepted: " << c.to;
  EXPECT_NE(msg.find("bad.yaml:"), std::string::npos) << msg;
  EXPECT_NE(msg.find(c.expect_key), std::string::npos) << msg;
  EXPECT_NE(msg.find(c.expect_text), std::string::npos) << msg;
}

INSTANTIATE_TEST_SUITE_P(
    Cases, BadScene,
    ::testing::Values(
        BadCase{"  duration: 2.0e-4", "  durration: 2.0e-4", "scene.durration", "did you mean 'duration'"},
        BadCase{"radius: 0.002, material: glass}", "radius: -0.002, material: glass}", "particles[0].radius",
                "allowed (0, inf) m"},
        BadCase{"friction: 0.45", "friction: -0.45", "interactions[1].friction", "allowed [0, inf)"},
        BadCase{"restitution: 0.8}", "restitution: 1.2}", "interactions[1].restitution", "allowed [0.001, 1]"},
        BadCase{"restitution: 0.8}", "restitution: 0}", "interactions[1].restitution", "allowed [0.001, 1]"},
        BadCase{"  gravity: [0, 0, 0]", "  gravity: [0, 0, 0]\n  timestep: 1.0e-9", "scene.timestep", "key given twice"},
        BadCase{"  pmma:  {", "  glass:  {", "materials.glass", "material defined twice"},
        BadCase{"  gravity: [0, 0, 0]", "  [a, b]: 3", "scene", "a key must be a plain name"},
        BadCase{"[0, 0, 0.0021]", "[1.0e7, 0, 0.0021]", "particles[0].position", "within 1000 m"},
        BadCase{"position: [0, 0, 0.0021], ", "", "particles[0].position", "required key is missing"},
        BadCase{"[0, 0, 0.0021]", "[0, 0, 0.0015]", "particles[0]", "overlaps wall 'base'"},
        BadCase{"[0, 0, 0.0021]", "[0.03, 0, 0.0021]", "particles[0]", "overlaps wall 'tube' or lies outside"},
        BadCase{"  timestep: 1.0e-8", "  timestep: 1.0e-5", "scene.timestep", "exceeds the stable bound"},
        BadCase{"  timestep: 1.0e-8", "  timestep: 1.0e-8 s", "scene.timestep", "is not a number"},
        BadCase{"material: glass}\noutput",
                "material: glass}\n  - {position: [0.001, 0, 0.0021], radius: 0.002, material: glass}\noutput",
                "particles[1]", "overlaps particles[0]"},
        BadCase{"material: steel}", "material: stell}", "walls[0].material", "unknown material 'stell'"}));

TEST(SceneInput, LineNumberPointsAtTheOffendingValue) {
  const std::string msg = refusal(replace(kExample, "restitution: 0.8}", "restitution: 1.2}"));
  EXPECT_NE(msg.find("bad.yaml:12:"), std::string::npos) << msg;
}

TEST(SceneInput, RigExitsNonZeroAndWritesNothingForABadScene) {
  const fs::path dir = temp_dir("bad");
  { std::ofstream(dir / "scene.yaml") << replace(kExample, "friction: 0.45", "friction: -1"); }
  const int rc = run_rig("run " + (dir / "scene.yaml").string() + " --out " + (dir / "out").string(), dir / "log.txt");
  EXPECT_NE(rc, 0);
  EXPECT_FALSE(fs::exists(dir / "out"));
  const std::string log = slurp(dir / "log.txt");
  EXPECT_NE(log.find("scene.yaml:12:"), std::string::npos) << log;
  EXPECT_NE(log.find("interactions[1].friction"), std::string::npos) << log;
  fs::remove_all(dir);
}

TEST(SceneInput, AutomaticTimeStepRespectsTheBound) {
  const sim::Scene s = sim::load_scene_text(replace(kExample, "  timestep: 1.0e-8            # s; omit it to use the automatic stable bound\n", ""), "auto.yaml");
  EXPECT_FALSE(s.timestep.has_value());
  const auto b = s.bound();
  EXPECT_DOUBLE_EQ(s.effective_timestep(), b.recommended);
  EXPECT_LT(b.recommended, b.stable);
  // Rayleigh time of a 4 mm glass bead: pi R sqrt(rho/G)/(0.1631 nu + 0.8766) = 5.35e-6 s.
  EXPECT_NEAR(b.rayleigh, 5.35e-6, 0.01e-6);
}

}  // namespace

namespace {

// A run that blows up keeps its output, says why in run_status.txt, and leaves
// a checkpoint; rig exits with 3.
TEST(SceneInput, UnphysicalRunStopsWithStatusAndCheckpoint) {
  const fs::path dir = temp_dir("blowup");
  // 200 m/s onto steel with a step accepted for a 1 m/s scene: the overlap
  // guard must stop it.
  std::string text = replace(kExample, "velocity: [0, 0, -1.0]", "velocity: [0, 0, -200.0]");
  text = replace(text, "  timestep: 1.0e-8 ", "  max_impact_speed: 1.0\n  timestep: 1.0e-6 ");
  { std::ofstream(dir / "scene.yaml") << text; }
  const int rc = run_rig("run " + (dir / "scene.yaml").string() + " --out " + (dir / "out").string() + " -q -j 1",
                         dir / "log.txt");
  EXPECT_EQ(rc, 3) << slurp(dir / "log.txt");
  EXPECT_NE(slurp(dir / "log.txt").find("excessive overlap"), std::string::npos) << slurp(dir / "log.txt");
  EXPECT_NE(slurp(dir / "out" / "run_status.txt").find("stopped at t ="), std::string::npos);
  EXPECT_TRUE(fs::exists(dir / "out" / "checkpoint.yaml"));
  EXPECT_TRUE(fs::exists(dir / "out" / "trajectory.csv"));
  fs::remove_all(dir);
}

}  // namespace
