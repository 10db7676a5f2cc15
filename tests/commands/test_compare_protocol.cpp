// `rig compare` on a run's own files gives back that run's steps.csv (the
// logs mark their steps, so both sides average the same windows), at the
// demo's scale and at the reference's (60 s steps, 20 s windows); and a log
// whose protocol differs from the simulation's is refused with exit 2 and
// the reason, never compared.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <sys/wait.h>
#include <unistd.h>

#include "../command_support.hpp"

namespace {

namespace fs = std::filesystem;

using rigtest::csv_rows;

rigtest::CommandResult rig(const std::string& args) { return rigtest::run_rig(args); }

// Compares a run's own LVM and catman CSV against the run: the simulation
// column is steps.csv's to 1e-4 of M g, and the lab column too, wall and
// base, within 2e-3 once the step mass is the grains' (the run poured whole
// grains; a lab's step mass is its nominal one).
void own_files_give_back_steps_csv(const fs::path& run) {
  const auto steps = csv_rows(run / "steps.csv");
  ASSERT_GE(steps.size(), 2u);
  const double grains_mass = std::stod(steps[0].at("loaded_mass_kg"));
  for (const char* ext : {"lvm", "csv"}) {
    const fs::path out = run / (std::string("compare_") + ext);
    char mass[64];
    std::snprintf(mass, sizeof mass, "%.9g", grains_mass);
    const rigtest::CommandResult o = rig("compare " + (run / "realization_1" / (std::string("acquisition.") + ext)).string() + " --sim " +
                         run.string() + " --step-mass " + mass + " --out " + out.string());
    ASSERT_EQ(o.status, 0) << o.text;
    const auto c = csv_rows(out / "compare.csv");
    ASSERT_EQ(c.size(), steps.size()) << o.text;
    for (std::size_t k = 0; k < steps.size(); ++k) {
      const double wall = std::stod(steps[k].at("wall_force_norm")), base = std::stod(steps[k].at("base_force_norm"));
      EXPECT_NEAR(std::stod(c[k].at("sim_wall_norm_mean")), wall, 1e-4) << ext << " step " << k + 1;
      EXPECT_NEAR(std::stod(c[k].at("sim_base_norm_mean")), base, 1e-4) << ext << " step " << k + 1;
      EXPECT_NEAR(std::stod(c[k].at("lab_wall_norm_mean")), wall, 2e-3) << ext << " step " << k + 1;
      EXPECT_NEAR(std::stod(c[k].at("lab_base_norm_mean")), base, 2e-3) << ext << " step " << k + 1;
    }
  }
}

// Made once for the tests below, removed at exit.
struct TempRun {
  fs::path dir;
  ~TempRun() { fs::remove_all(dir); }
};

const fs::path& demo_run() {
  static const TempRun run{[] {
    const fs::path d = fs::temp_directory_path() / ("rig_compare_own_" + std::to_string(getpid()));
    fs::remove_all(d);
    const rigtest::CommandResult o = rig("run " + std::string(RIG_SOURCE_DIR) + "/examples/demo/high_pour.yaml -q --out " + d.string());
    EXPECT_EQ(o.status, 0) << o.text;
    return d;
  }()};
  return run.dir;
}

TEST(CompareOwnFiles, GiveBackStepsCsvAtTheDemoScale) { own_files_give_back_steps_csv(demo_run()); }

TEST(CompareOwnFiles, GiveBackStepsCsvAtTheReferenceScale) {
  // The reference's 60 s steps and 20 s windows, with 60 grains a step to keep it short.
  const fs::path d = fs::temp_directory_path() / ("rig_compare_ref_" + std::to_string(getpid()));
  fs::remove_all(d);
  const rigtest::CommandResult o = rig("run --set protocol.steps=2 --set protocol.step_mass=0.005 -q --out " + d.string());
  ASSERT_EQ(o.status, 0) << o.text;
  own_files_give_back_steps_csv(d);
  fs::remove_all(d);
}

TEST(CompareProtocol, ALogOfAnotherProtocolIsRefused) {
  const fs::path sim = demo_run();
  // One pour of 50 g against the simulation's two of 24 g.
  const fs::path one = fs::temp_directory_path() / ("rig_compare_one50_" + std::to_string(getpid()));
  const rigtest::CommandResult made = rig("run " + std::string(RIG_SOURCE_DIR) +
                          "/examples/demo/high_pour.yaml --set protocol.steps=1 --set protocol.step_mass=0.05 -q --out " + one.string());
  ASSERT_EQ(made.status, 0) << made.text;
  const rigtest::CommandResult o = rig("compare " + (one / "realization_1" / "acquisition.lvm").string() + " --sim " + sim.string() + " --out " +
                       (one / "cmp").string());
  EXPECT_EQ(o.status, 2) << o.text;
  EXPECT_NE(o.text.find("1 step(s) found"), std::string::npos) << o.text;
  EXPECT_NE(o.text.find("0.024 kg per step"), std::string::npos) << o.text;
  EXPECT_NE(o.text.find("--step-mass"), std::string::npos) << o.text;
  EXPECT_FALSE(fs::exists(one / "cmp" / "compare.csv"));
  // A step mass that is not the simulation's: its steps would merge.
  const rigtest::CommandResult m = rig("compare " + (sim / "realization_1" / "acquisition.csv").string() + " --sim " + sim.string() +
                       " --step-mass 0.05 --out " + (one / "cmp").string());
  EXPECT_EQ(m.status, 2) << m.text;
  EXPECT_NE(m.text.find("the simulation pours 0.024 kg per step"), std::string::npos) << m.text;
  fs::remove_all(one);
}

}  // namespace
