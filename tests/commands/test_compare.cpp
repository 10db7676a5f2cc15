// `rig compare` end to end on emulated logs, whose step values are known from
// the emulator's own steps.csv: every step is found, the recovered means agree
// with the emulator's within the noise bound, a log compared with itself
// differs by exactly zero, and bad input is refused with exit code 2.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <sys/wait.h>
#include <unistd.h>

#include "lab_formats/lvm.hpp"

namespace {

namespace fs = std::filesystem;

std::vector<std::vector<std::string>> read_csv(const fs::path& p) {
  std::ifstream f(p);
  std::vector<std::vector<std::string>> rows;
  for (std::string line; std::getline(f, line);) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    rows.push_back(cells);
  }
  return rows;
}

std::size_t column(const std::vector<std::string>& header, const std::string& name) {
  for (std::size_t i = 0; i < header.size(); ++i)
    if (header[i] == name) return i;
  ADD_FAILURE() << "no column " << name;
  return 0;
}

TEST(Compare, EmulatedLogsGiveBackTheirStepValues) {
  const fs::path dir = fs::temp_directory_path() / ("rig_compare_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  // Gauges 100x finer than the rig's, so the 0.4 g steps of the tiny fill stand out.
  const std::string run = std::string(RIG_BINARY) + " run " + RIG_TEST_DATA + "/experiments/tiny_quiet_gauges.yaml -q -j 1 --out " +
                          (dir / "sim").string() +
                          " --set protocol.steps=2 --set protocol.waiting_time=2 --set protocol.averaging_window=0.5"
                          " --set realizations=2 > /dev/null 2>&1";
  ASSERT_EQ(std::system(run.c_str()), 0);
  const std::string logs = (dir / "sim" / "realization_1" / "acquisition.lvm").string() + " " +
                           (dir / "sim" / "realization_2" / "acquisition.lvm").string();
  const std::string cmp = std::string(RIG_BINARY) + " compare " + logs + " --sim " + (dir / "sim").string() + " --out " +
                          (dir / "cmp").string() + " > " + (dir / "out.txt").string() + " 2>&1";
  ASSERT_EQ(std::system(cmp.c_str()), 0);
  const auto c = read_csv(dir / "cmp" / "compare.csv");
  ASSERT_EQ(c.size(), 3u);  // header + both steps found
  const auto s = read_csv(dir / "sim" / "steps.csv");
  const std::size_t lab = column(c[0], "lab_wall_norm_mean"), sim = column(c[0], "sim_wall_norm_mean"),
                    diff = column(c[0], "difference"), n = column(c[0], "lab_n"), norm = column(s[0], "wall_force_norm");
  for (int k = 1; k <= 2; ++k) {
    SCOPED_TRACE("step " + std::to_string(k));
    EXPECT_EQ(c[k][n], "2");
    // The same logs on both sides, the same windows: they differ only by
    // the normalisation (the simulation's whole grains, the lab's nominal
    // step mass), well below 1e-4 of M g here.
    EXPECT_NEAR(std::stod(c[k][diff]), 0.0, 1e-4);
    EXPECT_NEAR(std::stod(c[k][lab]), std::stod(c[k][sim]), 1e-4);
    // The emulator's own window means (its exact windows) against the
    // detected windows: the noise bound for 1e-5 kg gauges over a 0.5 s
    // window of 0.4-0.8 g is about 7e-4 of the loaded weight; allow 3x.
    const double emulated = 0.5 * (std::stod(s[k][norm]) + std::stod(s[k + 2][norm]));
    EXPECT_NEAR(std::stod(c[k][lab]), emulated, 2e-3);
  }
  std::ifstream out(dir / "out.txt");
  std::stringstream text;
  text << out.rdbuf();
  EXPECT_NE(text.str().find("RMS difference 0.0000 over 2 steps"), std::string::npos) << text.str();
  // Each figure has its data: coloured pixels of the lines and markers (empty
  // axes are black, grey and white only).
  const std::string coloured = "/usr/bin/python3 -c \"import sys, matplotlib.image as m, numpy as n; a = m.imread(sys.argv[1]); "
                               "sys.exit(0 if (n.abs(a[..., 0] - a[..., 2]) > 0.2).sum() > 200 else 1)\" ";
  for (const char* png : {"compare_wall_force.png", "compare_trace.png"})
    EXPECT_EQ(std::system((coloured + (dir / "cmp" / png).string()).c_str()), 0) << png << " has no data";
  EXPECT_NE(text.str().find("lab base"), std::string::npos) << text.str();
  EXPECT_TRUE(fs::exists(dir / "cmp" / "metrics.csv"));

  // Without --step-mass or --quiet-seconds the whole log would be taken as
  // quiet: a log with pours (these gauges are 100x finer than the rig's, so the
  // 0.4 g pours stand out) is refused, saying what to give.
  const int rc = std::system((std::string(RIG_BINARY) + " calibrate " + (dir / "sim" / "realization_1" / "acquisition.lvm").string() +
                              " --out " + (dir / "never.yaml").string() + " > " + (dir / "pours.txt").string() + " 2>&1").c_str());
  std::ifstream pf(dir / "pours.txt");
  std::stringstream pt;
  pt << pf.rdbuf();
  EXPECT_EQ(WEXITSTATUS(rc), 2) << pt.str();
  EXPECT_NE(pt.str().find("it holds pours"), std::string::npos) << pt.str();
  EXPECT_NE(pt.str().find("--step-mass"), std::string::npos) << pt.str();
  EXPECT_FALSE(fs::exists(dir / "never.yaml"));

  // Refusals: a log that is not one, a missing channel, a directory that is no result.
  auto refused = [&](const std::string& args, const std::string& needle) {
    const int rc = std::system((std::string(RIG_BINARY) + " compare " + args + " > " + (dir / "err.txt").string() + " 2>&1").c_str());
    std::ifstream f(dir / "err.txt");
    std::stringstream t;
    t << f.rdbuf();
    EXPECT_EQ(WEXITSTATUS(rc), 2) << args << ": " << t.str();
    EXPECT_NE(t.str().find(needle), std::string::npos) << args << ": " << t.str();
  };
  refused((dir / "sim" / "steps.csv").string() + " --sim " + (dir / "sim").string(), "steps.csv");
  refused(logs + " --sim " + (dir / "sim").string() + " --wall 1,2 --base 40", "channel 40 does not exist");
  refused(logs + " --sim " + dir.string(), "experiment.yaml");
  fs::remove_all(dir);
}

// One realization on each side: there is no spread to take, so a step's
// standard error is the sensor noise on a step's value (the sensor model's,
// as `rig plan` computes it), not sd / sqrt(samples), which 1/f noise makes
// far too small. A lab log that is the emulated one plus 1 g on the wall
// (the paper's 1 g gauges, 20 s windows) then differs by a few standard
// errors, not by a hundred, and the output says which uncertainty it used.
TEST(Compare, OneRealizationIsJudgedByTheSensorsStepNoise) {
  const fs::path dir = fs::temp_directory_path() / ("rig_compare_n1_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  ASSERT_EQ(std::system((std::string(RIG_BINARY) + " run " + RIG_TEST_DATA + "/experiments/tiny.yaml -q -j 1 --out " +
                         (dir / "sim").string() +
                         " --set protocol.waiting_time=25 --set protocol.averaging_window=20 > /dev/null 2>&1")
                            .c_str()),
            0);
  const auto log = formats::read_lvm((dir / "sim" / "realization_1" / "acquisition.lvm").string());
  formats::LvmTable lab;
  lab.rate_hz = 2000.0;
  for (const auto& c : log.segments.at(0).channels) {
    lab.names.push_back(c.name);
    lab.units.push_back(c.unit);
    lab.columns.push_back(c.y);
    if (c.name.find("wall gauge") != std::string::npos)
      for (double& v : lab.columns.back()) v += 0.0005;  // 0.5 g on each of the two wall gauges
  }
  formats::write_lvm((dir / "lab.lvm").string(), lab, formats::LvmWriteOptions{});
  // The tiny fill's 0.4 g steps are below these gauges' noise: the pours' starts are given.
  const std::string cmp = std::string(RIG_BINARY) + " compare " + (dir / "lab.lvm").string() + " --sim " + (dir / "sim").string() +
                          " --step-starts 0.5,25.542 --out " + (dir / "cmp").string() + " > " + (dir / "out.txt").string() + " 2>&1";
  ASSERT_EQ(std::system(cmp.c_str()), 0);
  std::ifstream out(dir / "out.txt");
  std::stringstream text;
  text << out.rdbuf();
  const auto c = read_csv(dir / "cmp" / "compare.csv");
  ASSERT_EQ(c.size(), 3u) << text.str();
  const auto s = read_csv(dir / "sim" / "steps.csv");
  for (int k = 1; k <= 2; ++k) {
    SCOPED_TRACE("step " + std::to_string(k));
    const double mass = std::stod(s[k][column(s[0], "loaded_mass_kg")]);
    const double z = std::stod(c[k][column(c[0], "difference_in_se")]);
    const double se = std::stod(c[k][column(c[0], "lab_wall_norm_se")]) * mass;
    std::printf("  step %d: difference %+.3g kg, %.2f standard errors (step noise %.3g kg)\n", k,
                std::stod(c[k][column(c[0], "difference")]) * mass, z, se);
    EXPECT_NEAR(std::stod(c[k][column(c[0], "difference")]) * mass, -0.001, 2e-5);
    EXPECT_GT(std::fabs(z), 0.5);
    EXPECT_LT(std::fabs(z), 10.0);
    EXPECT_GT(se, 1e-4);  // 1 g gauges over a 20 s window with 1/f noise: a few tenths of a gram
    EXPECT_LT(se, 1e-3);
  }
  EXPECT_NE(text.str().find("sensor noise of one step (n = 1)"), std::string::npos) << text.str();
  EXPECT_NE(text.str().find("leaves out the flow's scatter"), std::string::npos) << text.str();
  fs::remove_all(dir);
}

// A step's gauge readings do not depend on how many steps follow it: the
// same seed with 1 and with 2 steps planned gives step 1 the same wall and
// base values, and the same record up to its end (the 1/f noise's lowest
// frequency is the gauge's, not 1 / the planned record).
TEST(Acquisition, AStepsReadingDoesNotDependOnTheStepsPlannedAfterIt) {
  const fs::path dir = fs::temp_directory_path() / ("rig_planned_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const std::string tiny = std::string(RIG_TEST_DATA) + "/experiments/tiny.yaml";
  for (int steps : {1, 2})
    ASSERT_EQ(std::system((std::string(RIG_BINARY) + " run " + tiny + " -q -j 1 --out " + (dir / std::to_string(steps)).string() +
                           " --set protocol.steps=" + std::to_string(steps) + " > /dev/null 2>&1")
                              .c_str()),
              0);
  const auto one = read_csv(dir / "1" / "steps.csv"), two = read_csv(dir / "2" / "steps.csv");
  ASSERT_EQ(one.size(), 2u);
  ASSERT_EQ(two.size(), 3u);
  for (const char* key : {"wall_force_kg", "base_force_kg", "dem_wall_force_kg"})
    EXPECT_EQ(one[1][column(one[0], key)], two[1][column(two[0], key)]) << key;
  const auto a = formats::read_lvm((dir / "1" / "realization_1" / "acquisition.lvm").string());
  const auto b = formats::read_lvm((dir / "2" / "realization_1" / "acquisition.lvm").string());
  ASSERT_EQ(a.segments.at(0).channels.size(), b.segments.at(0).channels.size());
  for (std::size_t c = 0; c < a.segments[0].channels.size(); ++c) {
    const auto& ya = a.segments[0].channels[c].y;
    const auto& yb = b.segments[0].channels[c].y;
    ASSERT_LE(ya.size(), yb.size());
    for (std::size_t i = 0; i < ya.size(); ++i) ASSERT_EQ(ya[i], yb[i]) << a.segments[0].channels[c].name << " row " << i;
  }
  fs::remove_all(dir);
}

// `rig calibrate` on an emulated log with a 20 s unloaded pre-record: the
// path resolutions (0.001 and 0.0023 kg) and the noise spectrum the emulator
// was given come back, and the fragment it writes is a sensors section that
// `rig validate` accepts in an experiment file.
TEST(Calibrate, EmulatedLogGivesBackItsNoise) {
  const fs::path dir = fs::temp_directory_path() / ("rig_calibrate_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const std::string tiny = std::string(RIG_TEST_DATA) + "/experiments/tiny.yaml";
  ASSERT_EQ(std::system((std::string(RIG_BINARY) + " run " + tiny + " -q -j 1 --out " + (dir / "sim").string() +
                         " --set protocol.steps=1 --set protocol.waiting_time=0.5 --set sensors.pre_record=20 > /dev/null 2>&1")
                            .c_str()),
            0);
  const fs::path frag = dir / "calibration.yaml";
  const std::string cal = std::string(RIG_BINARY) + " calibrate " + (dir / "sim" / "realization_1" / "acquisition.lvm").string() +
                          " --quiet-seconds 19 --out " + frag.string() + " > " + (dir / "out.txt").string() + " 2>&1";
  ASSERT_EQ(std::system(cal.c_str()), 0);
  std::ifstream f(frag);
  std::stringstream text;
  text << f.rdbuf();
  const std::string y = text.str();
  auto value_after = [&](std::size_t from, const std::string& key) {
    const std::size_t at = y.find(key + ": ", from);
    EXPECT_NE(at, std::string::npos) << key;
    return at == std::string::npos ? std::nan("") : std::stod(y.substr(at + key.size() + 2));
  };
  const std::size_t wall = y.find("name: wall"), base = y.find("name: base");
  ASSERT_NE(wall, std::string::npos);
  ASSERT_NE(base, std::string::npos);
  EXPECT_NEAR(value_after(wall, "resolution"), 0.001, 0.1 * 0.001);
  EXPECT_NEAR(value_after(base, "resolution"), 0.0023, 0.1 * 0.0023);
  for (std::size_t at : {wall, base}) {
    EXPECT_NEAR(value_after(at, "white_share"), 0.80, 0.1 * 0.80);
    EXPECT_NEAR(value_after(at, "pink_share"), 0.15, 0.3 * 0.15);  // two 19 s records: see Calibration.NoiseOfAGaugeIsRecovered
    EXPECT_NEAR(value_after(at, "hum_share"), 0.05, 0.1 * 0.05);
    EXPECT_EQ(value_after(at, "mains_hz"), 50.0);
    // The emulator was given no drift: the slope of 19 s of 1/f noise is not claimed as one.
    EXPECT_EQ(value_after(at, "drift_per_second"), 0.0);
  }
  {
    std::ifstream o(dir / "out.txt");
    std::stringstream ot;
    ot << o.rdbuf();
    EXPECT_NE(ot.str().find("not significant, written as 0"), std::string::npos) << ot.str();
  }
  // The fragment in place of the experiment's sensors section.
  std::ifstream t(tiny);
  std::string exp, line;
  while (std::getline(t, line)) {
    if (line.rfind("sensors:", 0) == 0) break;
    exp += line + "\n";
  }
  std::ofstream(dir / "calibrated.yaml") << exp << y;
  EXPECT_EQ(std::system((std::string(RIG_BINARY) + " validate " + (dir / "calibrated.yaml").string() + " > /dev/null 2>&1").c_str()), 0);

  // The same log in newtons and in grams (units in the header) calibrates to
  // the same resolution in kg, as rig compare reads them.
  const auto log = formats::read_lvm((dir / "sim" / "realization_1" / "acquisition.lvm").string());
  for (const auto& [unit, per_kg] : {std::pair<std::string, double>{"N", 9.81}, {"g", 1000.0}}) {
    formats::LvmTable t2;
    t2.rate_hz = 2000.0;
    for (const auto& c : log.segments.at(0).channels) {
      t2.names.push_back(c.name);
      const bool force = c.name.find("gauge") != std::string::npos || c.name == "wall" || c.name == "base";
      t2.units.push_back(force ? unit : c.unit);
      t2.columns.push_back(c.y);
      if (force)
        for (double& v : t2.columns.back()) v *= per_kg;
    }
    const fs::path other = dir / ("log_" + unit + ".lvm");
    formats::write_lvm(other.string(), t2, formats::LvmWriteOptions{});
    const fs::path frag2 = dir / ("cal_" + unit + ".yaml");
    ASSERT_EQ(std::system((std::string(RIG_BINARY) + " calibrate " + other.string() + " --quiet-seconds 19 --out " + frag2.string() +
                           " > /dev/null 2>&1").c_str()),
              0) << unit;
    std::ifstream g(frag2);
    std::stringstream gt;
    gt << g.rdbuf();
    const std::string y2 = gt.str();
    const std::size_t w2 = y2.find("name: wall");
    ASSERT_NE(w2, std::string::npos) << unit;
    const std::size_t r2 = y2.find("resolution: ", w2);
    ASSERT_NE(r2, std::string::npos) << unit;
    EXPECT_NEAR(std::stod(y2.substr(r2 + 12)), value_after(wall, "resolution"), 1e-3 * 0.001) << unit;
  }

  fs::remove_all(dir);
}

// `rig plan` on the tiny fill: every section of the report is there, the
// sensor noise on a step value is at least the white-noise floor
// sigma sqrt(white share) / sqrt(samples), and asking for a difference gives
// a number of realizations per configuration.
TEST(Plan, ReportOnTheTinyFill) {
  const fs::path dir = fs::temp_directory_path() / ("rig_plan_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const std::string cmd = std::string(RIG_BINARY) + " plan " + RIG_TEST_DATA +
                          "/experiments/tiny.yaml --set protocol.steps=4 --set protocol.waiting_time=0.5 --emulate-steps 2"
                          " --difference 0.01 --out " + dir.string() + " > /dev/null 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  std::ifstream f(dir / "plan.md");
  std::stringstream text;
  text << f.rdbuf();
  const std::string md = text.str();
  for (const char* section : {"## Expected signal per step", "## Realizations needed", "## Window and averaging", "## Channel ranges",
                              "## Files", "realizations of each", "no clipping"})
    EXPECT_NE(md.find(section), std::string::npos) << section << "\n" << md;
  // Two of four steps emulated, the tiny fill's wall force rising: the
  // counts are flagged as upper bounds; the ring-down check states a time,
  // not a vanishing residue; the file rate agrees with the total.
  EXPECT_NE(md.find("first 2 of 4 steps"), std::string::npos) << md;
  EXPECT_EQ(md.find("e-5"), std::string::npos) << md;
  EXPECT_NE(md.find("falls below a tenth of the resolution"), std::string::npos) << md;
  EXPECT_NE(md.find("- Window length:"), std::string::npos) << md;
  {
    const std::size_t at = md.find("take about ");
    ASSERT_NE(at, std::string::npos);
    const double total_mb = std::stod(md.substr(at + 11));
    const std::size_t per = md.find("; ", at);
    const double per_s = std::stod(md.substr(per + 2));
    const std::size_t over = md.find(" over ", per);
    const double seconds = std::stod(md.substr(over + 6));
    EXPECT_NEAR(per_s * seconds, total_mb, 0.05 * total_mb + 0.5) << md.substr(at, 200);
  }
  const auto rows = read_csv(dir / "plan.csv");
  ASSERT_EQ(rows.size(), 3u);
  // Wall path: resolution 0.001 kg, white share 0.8, a 0.1 s window of 200 samples.
  const double floor = 0.001 * std::sqrt(0.8) / std::sqrt(200.0);
  for (int k = 1; k <= 2; ++k) {
    const double noise_kg = std::stod(rows[k][column(rows[0], "sensor_noise_norm")]) * k * 0.000418879;
    EXPECT_GT(noise_kg, 0.9 * floor) << "step " << k;
    EXPECT_LT(noise_kg, 10.0 * floor) << "step " << k;
  }
  fs::remove_all(dir);
}

}  // namespace
