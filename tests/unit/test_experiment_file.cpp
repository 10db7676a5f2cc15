// Experiment files: the reference, defaults, refusals, checks before a run, and every example.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "common/yaml_reader.hpp"
#include "protocols/experiment.hpp"
#include "protocols/experiment_checks.hpp"

using namespace protocols;

namespace {

std::string tiny_text() { return common::read_text_file(std::string(RIG_TEST_DATA) + "/experiments/tiny.yaml"); }

std::string refusal(const std::string& text, const std::vector<std::string>& overrides = {}) {
  try {
    load_experiment_text(text, "exp.yaml", overrides);
  } catch (const common::InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Experiment, ReferenceDefaultsAreThePapers) {
  const Experiment e = load_experiment_text(reference_experiment_yaml(), "reference");
  EXPECT_DOUBLE_EQ(e.tube.tube_diameter, 0.052);
  EXPECT_DOUBLE_EQ(e.particle_diameter, 0.004);
  EXPECT_DOUBLE_EQ(e.step_mass(), 0.050);
  EXPECT_DOUBLE_EQ(e.flux(), 0.01);
  EXPECT_NEAR(e.pour_duration(), 5.0, 1e-12);
  EXPECT_EQ(e.step_count(), 10);
  EXPECT_DOUBLE_EQ(e.protocol.waiting_time, 60.0);
  EXPECT_DOUBLE_EQ(e.protocol.averaging_window, 20.0);
  EXPECT_NEAR(e.step_mass() / e.particle_mass(), 596.8, 0.1);  // rig.md: ~597 beads per step
  EXPECT_NEAR(experiment_timestep(e), 5.35e-7, 0.01e-7);
}

TEST(Experiment, StepMassScalesWithTheSquareOfTheDiameter) {
  const Experiment e = load_experiment_text(reference_experiment_yaml(), "reference",
                                            {"tube.diameter=0.105", "protocol.step_mass=~", "protocol.loaded_mass=1.0"});
  EXPECT_NEAR(e.step_mass(), 0.050 * std::pow(105.0 / 52.0, 2), 1e-12);
  EXPECT_EQ(e.step_count(), 5);  // ceil(1.0 / 0.2039)
}

TEST(Experiment, BeverlooFluxOfTheDefaultHopper) {
  const Experiment e = load_experiment_text(reference_experiment_yaml(), "reference", {"protocol.flux=~"});
  // W = C rho_b sqrt(g) (D_o - k d)^(5/2) = 0.58 * 1500 * sqrt(9.81) * (0.0127 - 0.006)^2.5
  EXPECT_NEAR(e.flux(), 0.58 * 1500 * std::sqrt(9.81) * std::pow(0.0067, 2.5), 1e-12);
  EXPECT_NEAR(e.flux(), 0.01, 0.0005);
}

TEST(Experiment, ResolvedExperimentReadsBackTheSame) {
  const Experiment e = load_experiment_text(tiny_text(), "tiny.yaml");
  const std::string resolved = resolved_yaml(e);
  const Experiment f = load_experiment_text(resolved, "resolved.yaml");
  EXPECT_EQ(resolved_yaml(f).substr(resolved_yaml(f).find('\n')), resolved.substr(resolved.find('\n')));
}

struct Bad { std::vector<std::string> set; const char* key; const char* text; };
class BadExperiment : public ::testing::TestWithParam<Bad> {};

TEST_P(BadExperiment, IsRefusedNamingTheKey) {
  const Bad b = GetParam();
  const std::string msg = refusal(reference_experiment_yaml(), b.set);
  ASSERT_FALSE(msg.empty()) << "accepted";
  EXPECT_NE(msg.find(b.key), std::string::npos) << msg;
  EXPECT_NE(msg.find(b.text), std::string::npos) << msg;
}

INSTANTIATE_TEST_SUITE_P(
    Cases, BadExperiment,
    ::testing::Values(Bad{{"protocol.fluxx=0.01"}, "protocol.fluxx", "did you mean 'flux'"},
                      Bad{{"particles.diameter=0.06"}, "particles.diameter", "below the tube diameter"},
                      Bad{{"protocol.flux=0"}, "protocol.flux", "allowed (0, inf) kg/s"},
                      Bad{{"protocol.step_mass=-0.05"}, "protocol.step_mass", "out of range"},
                      Bad{{"protocol.step_mass=5.0"}, "protocol.step_mass", "cannot fit below the release height"},
                      Bad{{"tube.wall_friction=-0.1"}, "tube.wall_friction", "allowed [0, inf)"},
                      Bad{{"tube.roughness=P80"}, "tube.roughness", "allowed: smooth, P120, P40"},
                      Bad{{"protocol.waiting_time=10", "protocol.averaging_window=20"}, "protocol.averaging_window",
                          "within the waiting time"},
                      Bad{{"protocol.release_height=2.0"}, "protocol.release_height", "within the tube"},
                      Bad{{"protocol.steps=ten"}, "protocol.steps", "is not an integer"},
                      Bad{{"tube.diameter=52 mm"}, "tube.diameter", "is not a number"},
                      Bad{{"protocol"}, "--set protocol", "expected key.path=value"}));

TEST(Experiment, RestitutionOutsideItsRangeIsRefusedWithTheLine) {
  std::string text = tiny_text();
  text.replace(text.find("restitution: 0.3}"), 17, "restitution: 1.3}");
  const std::string msg = refusal(text);
  EXPECT_NE(msg.find("exp.yaml:12:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("interactions[0].restitution"), std::string::npos) << msg;
}

TEST(Experiment, ATooLargeTimeStepIsRefusedBeforeTheRun) {
  const Experiment e = load_experiment_text(reference_experiment_yaml(), "reference", {"numerics.timestep=1e-5"});
  EXPECT_THROW(experiment_timestep(e), common::InputError);
  // The message names the source, the key, the value and the bound it exceeds.
  try {
    experiment_timestep(e);
  } catch (const common::InputError& err) {
    const std::string msg = err.what();
    EXPECT_NE(msg.find("reference: numerics.timestep: 1e-05 s exceeds the stable bound "), std::string::npos) << msg;
    EXPECT_NE(msg.find("(set by the Rayleigh time"), std::string::npos) << msg;
  }
}

// An adaptive step allowed above the stable bound runs (the benchmark measures
// it), but it is named before the run; at or below the bound, or with the
// adaptive step off, nothing is said.
TEST(Experiment, AnAdaptiveStepCapAboveTheStableBoundIsNamed) {
  const auto warnings = [](std::vector<std::string> sets) {
    return experiment_warnings(load_experiment_text(reference_experiment_yaml(), "reference", sets));
  };
  const Experiment e = load_experiment_text(reference_experiment_yaml(), "reference", {});
  const double bound = experiment_stable_timestep(e);
  ASSERT_GT(bound, 5e-7);
  ASSERT_LT(bound, 2e-6);
  const auto above = warnings({"shortcuts.max_timestep=2e-6"});
  ASSERT_EQ(above.size(), 1u);
  EXPECT_NE(above[0].find("reference: shortcuts.max_timestep: 2e-06 s is above the stable bound"), std::string::npos)
      << above[0];
  EXPECT_TRUE(warnings({}).empty());  // 0: the stable bound itself
  EXPECT_TRUE(warnings({"shortcuts.max_timestep=5e-7"}).empty());
  EXPECT_TRUE(warnings({"shortcuts.max_timestep=2e-6", "shortcuts.adaptive_timestep=false"}).empty());
}


// Every example experiment (one per case of the paper, in examples/lab and
// examples/simulation) loads and validates.
TEST(Experiment, EveryExampleValidates) {
  int count = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(std::string(RIG_SOURCE_DIR) + "/examples")) {
    if (!entry.is_regular_file() || entry.path().extension() != ".yaml") continue;
    std::ifstream in(entry.path());
    std::stringstream ss;
    ss << in.rdbuf();
    if (!is_experiment(ss.str())) continue;
    const Experiment e = load_experiment_file(entry.path().string());
    EXPECT_GT(experiment_timestep(e), 0.0) << entry.path();
    ++count;
  }
  EXPECT_GE(count, 20);
}

}  // namespace
