// `rig plan --campaign` on a small hand-made summary (2 cases x 2 steps, 3
// realizations each): the pooled scatter, its 90 % upper bound, Welch's t
// and degrees of freedom, and the realizations needed, against the same
// numbers computed by hand in scipy.stats (t.ppf, chi2.ppf).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <unistd.h>

#include "../command_support.hpp"
#include "common/statistics.hpp"

namespace {

namespace fs = std::filesystem;

using rigtest::csv_rows;

int run(const std::string& args) { return rigtest::run_rig("plan " + args).status; }

TEST(PlanCampaign, RealizationsNeededMatchAHandComputation) {
  const fs::path dir = fs::temp_directory_path() / ("rig_plan_campaign_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  ASSERT_EQ(run("--campaign " + std::string(RIG_TEST_DATA) + "/campaign --out " + dir.string()), 0);
  const auto rows = csv_rows(dir / "campaign_needed.csv");
  ASSERT_EQ(rows.size(), 2u);
  // By hand: pooled sd = sqrt((2 s1^2 + 2 s2^2) / 4) with 4 df, its 90 % upper
  // bound sd sqrt(4 / chi2_0.1(4)), the difference pour_3.5cm - reference,
  // two-sample counts at 95 % confidence and 80 % power.
  struct Hand { double delta, sd, t, dof; const char* sim; const char* sim_up; };
  const Hand hand[] = {{-0.008, 0.0031622776601683794, -3.0983866769659336, 2.941176470588235, "4", "11"},
                       {-0.025, 0.00824621125123532, -3.7130532861625287, 3.274787535410765, "4", "8"}};
  for (int k = 0; k < 2; ++k) {
    const auto& r = rows[static_cast<std::size_t>(k)];
    EXPECT_NEAR(std::stod(r.at("difference")), hand[k].delta, 1e-12) << k;
    EXPECT_NEAR(std::stod(r.at("dem_sd")), hand[k].sd, 1e-6 * hand[k].sd) << k;
    EXPECT_EQ(r.at("dem_dof"), "4");
    EXPECT_NEAR(std::stod(r.at("welch_t")), hand[k].t, 1e-4) << k;
    EXPECT_NEAR(std::stod(r.at("welch_dof")), hand[k].dof, 1e-4) << k;
    EXPECT_EQ(r.at("sim_needed"), hand[k].sim) << k;
    EXPECT_EQ(r.at("sim_needed_upper90"), hand[k].sim_up) << k;
    // A lab adds the sensor noise of a step value to the scatter: never fewer.
    const double noise = std::stod(r.at("sensor_noise_norm"));
    EXPECT_GT(noise, 0.0);
    EXPECT_EQ(std::stoi(r.at("lab_needed")),
              common::realizations_needed(std::hypot(hand[k].sd, noise), std::fabs(hand[k].delta), 0.95, 0.8, true));
    EXPECT_GE(std::stoi(r.at("lab_needed")), std::stoi(r.at("sim_needed")));
  }
  // A stated difference of 0.02 M g: 2 and 3 (step 1), 4 and 12 (step 2).
  // (the sensors of the tiny fill: a shorter noise computation)
  ASSERT_EQ(run(std::string(RIG_TEST_DATA) + "/experiments/tiny.yaml --campaign " + std::string(RIG_TEST_DATA) +
                "/campaign/summary.csv --difference 0.02 --out " + dir.string()),
            0);
  const auto given = csv_rows(dir / "campaign_needed.csv");
  ASSERT_EQ(given.size(), 2u);
  EXPECT_EQ(given[0].at("sim_needed"), "2");
  EXPECT_EQ(given[0].at("sim_needed_upper90"), "3");
  EXPECT_EQ(given[1].at("sim_needed"), "4");
  EXPECT_EQ(given[1].at("sim_needed_upper90"), "12");
  EXPECT_EQ(given[0].at("welch_t"), "nan");
  // The seed scatter table has every point's step.
  EXPECT_EQ(csv_rows(dir / "campaign_scatter.csv").size(), 4u);
  fs::remove_all(dir);
}

TEST(PlanCampaign, RefusesWhatIsNotACampaign) {
  const fs::path dir = fs::temp_directory_path() / ("rig_plan_campaign_bad_" + std::to_string(::getpid()));
  EXPECT_EQ(run("--campaign /nonexistent/campaign --out " + dir.string()), 2);
  // An experiment file is not a summary.
  EXPECT_EQ(run("--campaign " + std::string(RIG_TEST_DATA) + "/experiments/tiny.yaml --out " + dir.string()), 2);
  fs::remove_all(dir);
}

}  // namespace
