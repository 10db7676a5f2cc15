// Sweep files (protocols/sweep.hpp) and `rig sweep` on this machine: the
// jobs and their seeds, refusals that name file, line and key, and a tiny
// campaign that gives the same summary.csv whether it runs through, is
// rerun, runs under mpirun or as a Slurm array, or is killed midway and rerun.
#include <H5Cpp.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "../command_support.hpp"
#include "common/yaml_reader.hpp"
#include "protocols/experiment_checks.hpp"
#include "protocols/run_cost.hpp"
#include "protocols/step_filling.hpp"
#include "protocols/sweep.hpp"

namespace fs = std::filesystem;

namespace {

protocols::Experiment load(const std::string& file, const std::vector<std::string>& overrides) {
  if (file.empty()) return protocols::load_experiment_text(protocols::reference_experiment_yaml(), "reference", overrides);
  return protocols::load_experiment_file(file, overrides);
}

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("rig_test_sweep_" + name + "_" + std::to_string(getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

fs::path write(const fs::path& p, const std::string& text) {
  std::ofstream(p) << text;
  return p;
}

std::string refusal(const std::string& text) {
  const fs::path d = fresh_dir("bad");
  try {
    protocols::load_sweep_file(write(d / "s.yaml", text).string(), load);
  } catch (const common::InputError& e) {
    fs::remove_all(d);
    return e.what();
  }
  fs::remove_all(d);
  return "";
}

// A sweep file of this text, loaded (its folder removed afterwards).
protocols::Sweep sweep_from(const std::string& name, const std::string& text) {
  const fs::path d = fresh_dir(name);
  const auto w = protocols::load_sweep_file(write(d / "s.yaml", text).string(), load);
  fs::remove_all(d);
  return w;
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

}  // namespace

TEST(SweepFile, GridJobsAndSeedsDependOnThePointAndRealizationAlone) {
  const auto w = sweep_from("grid",
      "sweep:\n"
      "  set: {protocol.steps: 3}\n"
      "  axes:\n"
      "    - {key: tube.roughness, values: [smooth, P40]}\n"
      "    - {key: protocol.release_height, range: {from: 0.1, to: 0.3, step: 0.1}}\n"
      "  realizations: 2\n"
      "  seed: 7\n");
  ASSERT_EQ(w.points(), 6);
  EXPECT_EQ(w.point_values(0), (std::vector<std::string>{"smooth", "0.1"}));
  EXPECT_EQ(w.point_values(2), (std::vector<std::string>{"smooth", "0.3"}));  // the last axis varies fastest
  EXPECT_EQ(w.point_values(5), (std::vector<std::string>{"P40", "0.3"}));
  const auto jobs = w.jobs();
  ASSERT_EQ(jobs.size(), 12u);
  EXPECT_EQ(jobs[0].seed, 7);
  EXPECT_EQ(jobs[1].seed, 8);
  EXPECT_EQ(jobs[11].seed, 8);
  EXPECT_EQ(jobs[3].overrides, (std::vector<std::string>{"protocol.steps=3", "tube.roughness=smooth",
                                                         "protocol.release_height=0.2", "realizations=1", "seed=8"}));
  // Each job's experiment is the base with its overrides.
  const auto e = load("", jobs[11].overrides);
  EXPECT_EQ(e.protocol.steps, 3);
  EXPECT_EQ(e.seed, 8u);
  EXPECT_DOUBLE_EQ(e.protocol.release_height, 0.3);
}

TEST(SweepFile, ZipPairsTheAxes) {
  const auto w = sweep_from("zip",
      "sweep:\n"
      "  axes:\n"
      "    - {key: tube.diameter, values: [0.044, 0.105]}\n"
      "    - {key: protocol.step_mass, values: [0.036, 0.204]}\n"
      "  combine: zip\n");
  ASSERT_EQ(w.points(), 2);
  EXPECT_EQ(w.point_values(1), (std::vector<std::string>{"0.105", "0.204"}));
}

// A cases axis: named sets of overrides, any number of keys each.
TEST(SweepFile, CasesBringTheirOwnOverrides) {
  const auto w = sweep_from("cases",
      "sweep:\n"
      "  set: {protocol.steps: 2}\n"
      "  axes:\n"
      "    - cases:\n"
      "        reference: {}\n"
      "        low_pour: {protocol.pour_height_above_surface: 0.035, protocol.radial_velocity: 0.1}\n"
      "    - {key: tube.roughness, values: [smooth, P40]}\n"
      "  realizations: 1\n");
  ASSERT_EQ(w.points(), 4);
  EXPECT_EQ(w.axes[0].key, "case");
  EXPECT_EQ(w.point_values(3), (std::vector<std::string>{"low_pour", "P40"}));
  EXPECT_EQ(w.point_overrides(0), (std::vector<std::string>{"protocol.steps=2", "tube.roughness=smooth"}));
  EXPECT_EQ(w.point_overrides(3), (std::vector<std::string>{"protocol.steps=2", "protocol.pour_height_above_surface=0.035",
                                                            "protocol.radial_velocity=0.1", "tube.roughness=P40"}));
  const auto e = load("", w.jobs()[2].overrides);
  ASSERT_TRUE(e.protocol.pour_height_above_surface.has_value());
  EXPECT_DOUBLE_EQ(*e.protocol.pour_height_above_surface, 0.035);
  EXPECT_DOUBLE_EQ(e.protocol.radial_velocity, 0.1);
}

// The expected run time: the reference's first step from the rates measured
// on it (about 330 s on one thread of the 2-core Xeon; see docs/campaigns.md),
// a deeper step costs more by the bed below it, and a grain 2x smaller costs
// The calibration machine's measured reference steps (47, 192 and 361 s,
// docs/campaigns.md), a bed's cost rising with its depth, and 8x the grains
// at about half the time step.
TEST(SweepFile, ExpectedCpuTimeFollowsTheGrainsAndTheTimeStep) {
  auto ref = load("", {"protocol.steps=3"});
  const auto c = protocols::estimate_run_cost(ref);
  ASSERT_EQ(c.step_seconds.size(), 3u);
  EXPECT_NEAR(c.step_seconds[0], 47.0, 5.0);
  EXPECT_NEAR(c.step_seconds[1], 192.0, 20.0);
  EXPECT_NEAR(c.step_seconds[2], 361.0, 36.0);
  EXPECT_GT(c.step_seconds[2] - c.step_seconds[1], c.step_seconds[1] - c.step_seconds[0]);  // a deeper bed costs more per grain
  EXPECT_NEAR(c.grains, 3 * 596.83, 0.1);
  const auto small = protocols::estimate_run_cost(load("", {"protocol.steps=3", "particles.diameter=0.002"}));
  const double dt_ratio = protocols::experiment_timestep(ref) /
                          protocols::experiment_timestep(load("", {"protocol.steps=3", "particles.diameter=0.002"}));
  EXPECT_GT(small.seconds / c.seconds, 0.8 * 8.0 * dt_ratio);
  EXPECT_LT(small.seconds / c.seconds, 1.25 * 8.0 * dt_ratio);
  EXPECT_GT(dt_ratio, 1.5);
  // A loaded mass sets the steps: 0.5 kg in steps of 0.025 kg is 20 steps,
  // dearer than 10 of 0.050 kg (the same grains, each step's pour over a bed).
  const auto fine = protocols::estimate_run_cost(load("", {"protocol.loaded_mass=0.5", "protocol.step_mass=0.025"}));
  EXPECT_EQ(fine.step_seconds.size(), 20u);
  EXPECT_GT(fine.seconds, protocols::estimate_run_cost(load("", {})).seconds);
  // Longest first: the larger-grain point is the cheaper, so the smaller's jobs go first.
  const auto w = sweep_from("estimate",
      "sweep:\n  set: {protocol.steps: 2}\n  axes:\n    - {key: particles.diameter, values: [0.004, 0.002]}\n"
      "  realizations: 2\n");
  EXPECT_EQ(w.longest_first({0, 1, 2, 3}), (std::vector<std::size_t>{2, 3, 0, 1}));
  EXPECT_GT(w.jobs()[2].cpu_seconds, 7.0 * w.jobs()[0].cpu_seconds);
  // Equal costs: every point's first realization before any second one.
  const auto cases = sweep_from("equal",
      "sweep:\n  set: {protocol.steps: 2}\n  axes:\n    - {key: protocol.pour_height_above_surface, values: [0.035, 0.085]}\n"
      "  realizations: 2\n");
  ASSERT_EQ(cases.jobs()[0].cpu_seconds, cases.jobs()[2].cpu_seconds);
  EXPECT_EQ(cases.longest_first({0, 1, 2, 3}), (std::vector<std::size_t>{0, 2, 1, 3}));
}

struct BadSweep { const char* text; const char* where; const char* what; };
class BadSweepFile : public ::testing::TestWithParam<BadSweep> {};

TEST_P(BadSweepFile, IsRefusedWithFileLineAndKey) {
  const BadSweep b = GetParam();
  const std::string msg = refusal(b.text);
  ASSERT_FALSE(msg.empty()) << "accepted: " << b.text;
  EXPECT_NE(msg.find(b.where), std::string::npos) << msg;
  EXPECT_NE(msg.find(b.what), std::string::npos) << msg;
}

INSTANTIATE_TEST_SUITE_P(
    Cases, BadSweepFile,
    ::testing::Values(
        BadSweep{"sweep:\n  axis:\n    - {key: tube.roughness, values: [P40]}\n", "s.yaml:2:", "did you mean 'axes'"},
        BadSweep{"sweep:\n  axes:\n    - {key: tube.rughness, values: [P40]}\n", "s.yaml:3:", "sweep.axes[0] (point 1: tube.rughness"},
        BadSweep{"sweep:\n  axes:\n    - {key: tube.roughness, values: []}\n", "s.yaml:3:", "at least one value"},
        BadSweep{"sweep:\n  axes:\n    - {key: protocol.flux, range: {from: 0.01, to: 0.02, step: -0.005}}\n",
                 "s.yaml:3:", "sweep.axes[0].range.step"},
        BadSweep{"sweep:\n  axes:\n    - {key: protocol.flux, values: [0.01, -1]}\n", "s.yaml:3:", "protocol.flux"},
        BadSweep{"sweep:\n  axes:\n    - {key: tube.roughness, values: [P40]}\n  combine: cross\n", "s.yaml:4:",
                 "allowed: grid, zip"},
        BadSweep{"sweep:\n  realizations: 0\n", "s.yaml:2:", "sweep.realizations"},
        BadSweep{"sweep:\n  experiment: nowhere.yaml\n", "s.yaml:2:", "no such file"},
        BadSweep{"sweep:\n  axes:\n    - cases: {a: {}, b: {tube.rughness: P40}}\n", "s.yaml:3:", "point 2: case = b"},
        BadSweep{"sweep:\n  axes:\n    - cases: {a: {}, b: {protocol.flux: -1}}\n", "s.yaml:3:", "protocol.flux"},
        BadSweep{"sweep:\n  axes:\n    - {cases: {a: {}}, key: tube.roughness}\n", "s.yaml:3:", "cases axis takes cases"},
        BadSweep{"sweep:\n  axes:\n    - cases: {}\n", "s.yaml:3:", "at least one case"},
        BadSweep{"sweep:\n  axes:\n    - cases: [P40]\n", "s.yaml:3:", "sweep.axes[0].cases"}));

// Two points x two realizations of a 40-grain step: summary.csv holds each
// point's mean, sd and standard error over both realizations; a rerun keeps
// every finished job; mpirun -n 3, a Slurm job array and a sweep killed
// (SIGKILL) midway and rerun all give the same summary.csv, byte for byte.
TEST(Sweep, MpiSlurmAndAKilledSweepGiveTheSummaryOfARunThrough) {
  const fs::path d = fresh_dir("run");
  fs::copy_file(fs::path(RIG_TEST_DATA) / "experiments" / "tiny.yaml", d / "tiny.yaml");
  write(d / "s.yaml",
        "sweep:\n"
        "  experiment: tiny.yaml\n"
        "  set: {protocol.steps: 1, protocol.waiting_time: 0.3, protocol.averaging_window: 0.05}\n"
        "  axes:\n"
        "    - {key: protocol.release_height, values: [0.03, 0.05]}\n"
        "  realizations: 2\n");
  const std::string rig = RIG_BINARY;
  const std::string base = rig + " sweep " + (d / "s.yaml").string() + " -n 2 -q --out ";
  ASSERT_EQ(std::system((base + (d / "through").string()).c_str()), 0);
  const std::string through = slurp(d / "through" / "summary.csv");
  std::istringstream lines(through);
  std::string header, row;
  std::getline(lines, header);
  int rows = 0;
  while (std::getline(lines, row)) {
    ++rows;
    EXPECT_NE(row.find(",1,2,"), std::string::npos) << row;  // step 1, two realizations
  }
  EXPECT_EQ(rows, 2);
  EXPECT_NE(header.find("dem_wall_norm_se"), std::string::npos);
  // The base force carries the loaded weight: its mean is about 1 M g.
  const auto cells = [](const std::string& r) {
    std::vector<std::string> c;
    std::stringstream ss(r);
    for (std::string x; std::getline(ss, x, ',');) c.push_back(x);
    return c;
  };
  const auto head = cells(header), first = cells(through.substr(header.size() + 1, through.find('\n', header.size() + 1) - header.size() - 1));
  const auto col = std::find(head.begin(), head.end(), "dem_base_norm_mean") - head.begin();
  EXPECT_NEAR(std::stod(first.at(col)), 1.0, 0.05);

  // campaign.h5 holds the same summary (read back through HDF5) and each job's steps;
  // a figure per axis is drawn.
  {
    H5::H5File h5((d / "through" / "campaign.h5").string(), H5F_ACC_RDONLY);
    const auto read = [&](const std::string& name) {
      H5::DataSet ds = h5.openDataSet(name);
      hsize_t n = 0;
      ds.getSpace().getSimpleExtentDims(&n);
      std::vector<double> v(n);
      ds.read(v.data(), H5::PredType::NATIVE_DOUBLE);
      return v;
    };
    const auto mean = read("/summary/dem_base_norm_mean");
    ASSERT_EQ(mean.size(), 2u);
    EXPECT_NEAR(mean[0], std::stod(first.at(col)), 1e-8);
    EXPECT_EQ(read("/points/p02/r2/step"), (std::vector<double>{1.0}));
    EXPECT_NEAR(read("/points/p02/r2/release_height_m")[0], 0.05, 0.005);
  }
  EXPECT_TRUE(fs::exists(d / "through" / "figures" / "wall_force_protocol.release_height.png"));

  // A rerun keeps every job.
  ASSERT_EQ(std::system((base + (d / "through").string()).c_str()), 0);
  EXPECT_EQ(slurp(d / "through" / "summary.csv"), through);

  // Under MPI (OpenMPI from scripts/setup): rank 0 hands the jobs to two ranks; the same summary.
  ASSERT_EQ(std::system("command -v mpirun > /dev/null"), 0) << "mpirun missing: run scripts/setup";
  ASSERT_EQ(std::system(("mpirun --allow-run-as-root --oversubscribe -n 3 " + rig + " sweep " + (d / "s.yaml").string() +
                         " -q --out " + (d / "mpi").string())
                            .c_str()),
            0);
  EXPECT_EQ(slurp(d / "mpi" / "summary.csv"), through);

  // As a Slurm job array on a real single-node Slurm (scripts/slurm-local:
  // munged, slurmctld and slurmd on this machine), merged afterwards.
  const fs::path sl = d / "slurm";
  const std::string script = std::string(RIG_SOURCE_DIR) + "/scripts/slurm-local";
  if (getuid() != 0 || std::system("command -v slurmctld sbatch > /dev/null") != 0) {
    std::printf("Slurm part skipped: %s\n", getuid() != 0 ? "needs root (SlurmUser=root)" : "slurm-wlm is not installed");
  } else {
    ASSERT_EQ(std::system((script + " start " + (sl / "daemons").string()).c_str()), 0);
    const std::string env = "SLURM_CONF=" + (sl / "daemons" / "slurm.conf").string() + " ";
    const std::string file = (d / "s.yaml").string(), out = (sl / "out").string();
    EXPECT_EQ(std::system((rig + " sweep " + file + " --slurm " + out + " > /dev/null").c_str()), 0);
    EXPECT_EQ(std::system((env + "sbatch -Q " + out + "/sweep.sbatch > /dev/null").c_str()), 0);
    bool left = true;
    for (int k = 0; k < 3000 && left; ++k) {  // up to 10 min
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
      left = std::system((env + "squeue -h | grep -q .").c_str()) == 0;
    }
    EXPECT_FALSE(left) << "the array did not finish";
    EXPECT_EQ(std::system((rig + " sweep " + file + " --merge " + out + " > /dev/null").c_str()), 0);
    EXPECT_EQ(slurp(sl / "out" / "summary.csv"), through);
    std::system((script + " stop " + (sl / "daemons").string()).c_str());
  }

  // Killed midway: once the first job has finished.
  const fs::path killed = d / "killed";
  const pid_t pid = fork();
  if (pid == 0) {
    execl(rig.c_str(), rig.c_str(), "sweep", (d / "s.yaml").c_str(), "-n", "2", "-q", "--out", killed.c_str(),
          static_cast<char*>(nullptr));
    _exit(127);
  }
  const auto t0 = std::chrono::steady_clock::now();
  bool some_done = false;
  while (!some_done && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(300)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    for (const char* j : {"p01/r1", "p01/r2", "p02/r1", "p02/r2"}) some_done |= fs::exists(killed / "points" / j / "job_done");
  }
  ASSERT_TRUE(some_done);
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  // The orphaned jobs stop at their checkpoints (SIGTERM from the dying sweep).
  for (int k = 0; k < 600 && std::system(("pgrep -f " + killed.string() + "/points > /dev/null").c_str()) == 0; ++k)
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  ASSERT_EQ(std::system((base + killed.string()).c_str()), 0);
  EXPECT_EQ(slurp(killed / "summary.csv"), through);
  fs::remove_all(d);
}

// Every sweep file shipped (the paper's study, the examples) loads: each of
// its points is a valid experiment.
TEST(SweepFile, EveryShippedSweepValidates) {
  int files = 0, points = 0;
  for (const char* dir : {"/examples/paper", "/examples/sweeps"})
    for (const auto& entry : fs::directory_iterator(std::string(RIG_SOURCE_DIR) + dir)) {
      if (entry.path().extension() != ".yaml") continue;
      const auto w = protocols::load_sweep_file(entry.path().string(), load);
      ++files;
      points += w.points();
    }
  EXPECT_GE(files, 15);
  EXPECT_GE(points, 30);
}

namespace {

std::string command_output(const std::string& cmd) { return rigtest::run_command(cmd).text; }

// The wall time of `rig sweep --estimate`'s last line ("about H:MM:SS of wall time").
double estimated_wall_seconds(const std::string& text) {
  const std::size_t at = text.rfind("about ");
  int h = 0, m = 0, s = 0;
  if (at == std::string::npos || std::sscanf(text.c_str() + at, "about %d:%d:%d", &h, &m, &s) != 3) return -1.0;
  return 3600.0 * h + 60.0 * m + s;
}

}  // namespace

// The estimate follows the machine: on the demo's sweep (two realizations of
// the high pour, one worker) the probe-scaled estimate is within 1.5x of the
// time the sweep takes, and once the jobs are done the estimate scaled by
// them is within 1.2x. The probe is run afresh (an empty cache), in the same
// conditions as the sweep.
TEST(SweepEstimate, FollowsTheMachineOnTheDemoSweep) {
  const fs::path d = fresh_dir("estimate");
  const std::string rig = "RIG_CACHE_DIR=" + (d / "cache").string() + " " + RIG_BINARY;
  const std::string file = std::string(RIG_TEST_DATA) + "/sweeps/demo_sweep.yaml";
  const std::string before = command_output(rig + " sweep --estimate " + file + " -n 1");
  ASSERT_NE(before.find("speed probe"), std::string::npos) << before;
  const double expected = estimated_wall_seconds(before);
  ASSERT_GT(expected, 0.0) << before;
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(std::system((rig + " sweep " + file + " -n 1 -q --out " + (d / "s").string() + " > /dev/null").c_str()), 0);
  const double measured = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_LT(expected, 1.5 * measured) << before;
  EXPECT_GT(expected, measured / 1.5) << before;
  const std::string after = command_output(rig + " sweep --estimate " + file + " -n 1 --out " + (d / "s").string());
  EXPECT_NE(after.find("the 2 finished job(s)"), std::string::npos) << after;
  const double rescaled = estimated_wall_seconds(after);
  EXPECT_LT(rescaled, 1.2 * measured) << after;
  EXPECT_GT(rescaled, measured / 1.2) << after;
  // A second estimate reads the cached probe.
  EXPECT_NE(command_output(rig + " sweep --estimate " + file).find("(cached)"), std::string::npos);
  fs::remove_all(d);
}
