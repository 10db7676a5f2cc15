// The stepwise filling protocol run end to end on the tiny experiment: mass
// and static balance, determinism, outputs, snapshots, the fast-forward,
// stop, kill and resume.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

#include <H5Cpp.h>

#include "common/yaml_reader.hpp"
#include "formats/checkpoint_file.hpp"
#include "lab_formats/lvm.hpp"
#include "formats/vtk_output.hpp"
#include "protocols/experiment.hpp"
#include "protocols/experiment_checks.hpp"
#include "protocols/step_filling.hpp"

using namespace protocols;

namespace {

std::string tiny_text() { return common::read_text_file(std::string(RIG_TEST_DATA) + "/experiments/tiny.yaml"); }

// The protocol end to end (one thread, noise off so the ADC step is the only
// error of the chain): poured mass per step, step windows spaced by the pour
// duration implied by the flux plus the waiting time, static balance through
// the sensors (0.5% plus two ADC steps) and in the DEM (0.1%), once the bed
// is at rest (with 0.4 s of waiting some realizations still move in the
// first step's averaging window).
TEST(StepFilling, PoursTheStepMassAndBalancesTheWeight) {
  const Experiment e = load_experiment_text(
      tiny_text(), "tiny.yaml",
      {"sensors.paths=[{name: wall, wall: tube, direction: up, resolution: 0}, {name: base, wall: base, direction: down, resolution: 0}]",
       "protocol.waiting_time=0.6"});  // long enough for every realization to come to rest
  const RealizationResult r = run_realization(e, 0, 1);
  ASSERT_EQ(r.steps.size(), 2u);
  const double m_p = e.particle_mass();
  const double step = e.pour_duration() + e.protocol.waiting_time;
  EXPECT_NEAR(e.pour_duration(), 4.1888e-4 / 0.01, 1e-12);
  for (int k = 0; k < 2; ++k) {
    const auto& s = r.steps[k];
    EXPECT_EQ(s.grains, 40);
    EXPECT_NEAR(s.loaded_mass_kg, 40 * (k + 1) * m_p, 1e-15);
    EXPECT_NEAR(r.acquisition_spec.steps[k].start, k * step, 1e-12);
    EXPECT_NEAR(r.acquisition_spec.steps[k].end - r.acquisition_spec.steps[k].average_from, e.protocol.averaging_window, 1e-12);
    const double lab = s.base_force_kg - s.wall_force_kg, dem = s.dem_base_force_kg - s.dem_wall_force_kg;
    std::printf("step %d: loaded %.6e kg, gauges base - wall %.6e kg, DEM %.6e kg\n", k + 1, s.loaded_mass_kg, lab, dem);
    EXPECT_NEAR(lab, s.loaded_mass_kg, 0.005 * s.loaded_mass_kg + 3e-5);
    EXPECT_NEAR(dem, s.loaded_mass_kg, 0.001 * s.loaded_mass_kg);
    EXPECT_GT(s.h_over_d, 0.5);
  }
}

// Deep-bed rest in the protocol: with the bed below one grain diameter under
// the surface resting during each pour, the whole bed is woken after it and
// carries the loaded weight again: DEM base - wall within 0.1% at every step.
TEST(StepFilling, DeepBedRestStillBalancesTheWeight) {
  const Experiment e = load_experiment_text(
      tiny_text(), "tiny.yaml", {"protocol.steps=3", "shortcuts.deep_bed_depth=0.002", "protocol.waiting_time=0.6"});
  const RealizationResult r = run_realization(e, 0, 1);
  ASSERT_EQ(r.steps.size(), 3u);
  for (const auto& s : r.steps) {
    const double dem = s.dem_base_force_kg - s.dem_wall_force_kg;
    std::printf("step %d: h/d %.2f, loaded %.6e kg, DEM base - wall %.6e kg\n", s.step, s.h_over_d, s.loaded_mass_kg, dem);
    EXPECT_NEAR(dem, s.loaded_mass_kg, 0.001 * s.loaded_mass_kg);
  }
}

TEST(StepFilling, SameSeedSameNumbersAndFixedHeightAboveTheSurface) {
  const std::vector<std::string> set = {"protocol.steps=2", "protocol.waiting_time=0.1", "protocol.averaging_window=0.02",
                                        "protocol.pour_height_above_surface=0.02", "realizations=1"};
  const Experiment e = load_experiment_text(tiny_text(), "tiny.yaml", set);
  const RealizationResult a = run_realization(e, 0, 1), b = run_realization(e, 0, 1), c = run_realization(e, 1, 1);
  EXPECT_EQ(a.steps[1].base_force_kg, b.steps[1].base_force_kg);
  EXPECT_EQ(a.steps[1].dem_wall_force_kg, b.steps[1].dem_wall_force_kg);
  EXPECT_NE(a.steps[1].dem_base_force_kg, c.steps[1].dem_base_force_kg);  // another realization differs
  // Release at H above the free surface, measured when the pour starts.
  EXPECT_NEAR(a.steps[0].release_height_m, 0.02 + 0.001, 1e-12);  // empty tube: surface at 0
  EXPECT_NEAR(a.steps[1].release_height_m, a.steps[0].fill_height_m + 0.02 + 0.001, 2e-3);
}

// `rig run EXPERIMENT.yaml` end to end: every output parses.
TEST(StepFilling, EndToEndRunWritesOutputsThatParse) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("rig_exp_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const std::string cmd = std::string(RIG_BINARY) + " run " + RIG_TEST_DATA + "/experiments/tiny.yaml --out " + dir.string() +
                          " -q -j 1 --set protocol.steps=1 --set protocol.waiting_time=0.1 --set protocol.averaging_window=0.02"
                          " > " + (fs::temp_directory_path() / "rig_exp.log").string() + " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  std::ifstream steps(dir / "steps.csv");
  std::string header, row;
  std::getline(steps, header);
  for (const char* col : {"realization", "step", "loaded_mass_kg", "fill_height_m", "h_over_d", "wall_force_kg",
                          "base_force_kg", "wall_force_norm", "base_force_norm", "dem_wall_force_kg", "dem_base_force_kg"})
    EXPECT_NE(header.find(col), std::string::npos) << col;
  ASSERT_TRUE(std::getline(steps, row));
  EXPECT_EQ(row.rfind("1,1,", 0), 0u) << row;
  EXPECT_TRUE(fs::exists(dir / "summary.csv"));
  // The stored resolved experiment is itself a valid experiment.
  EXPECT_NO_THROW(load_experiment_file((dir / "experiment.yaml").string()));
  const auto lvm = formats::read_lvm((dir / "realization_1" / "acquisition.lvm").string());
  EXPECT_EQ(lvm.segments.at(0).channels.back().name, "step");
  H5::H5File f((dir / "realization_1" / "run.h5").string(), H5F_ACC_RDONLY);
  EXPECT_NO_THROW(f.openDataSet("observables/steps/layer_z_force"));
  for (const char* png : {"fig1b_trace.png", "fig1c_wall_force.png", "fig6_layers.png"})
    EXPECT_TRUE(fs::exists(dir / png)) << png << " (python3-matplotlib and python3-h5py come with scripts/setup)";
  fs::remove_all(dir);
}


// ParaView snapshots: one .vtp per frame with the point data, a .pvd listing
// them, the walls as surfaces.
TEST(Snapshots, SeriesListsEveryFrameWithItsPointData) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("rig_vtk_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  sim::MaterialTable t;
  const int g = t.add_material({"glass", 10e9, 0.2, 2500});
  t.set_interaction(g, g, {0.4, 0.9});
  sim::SimulationSettings set;
  set.timestep = 1e-6;
  sim::DemSystem sys(t, set);
  sim::Wall base;
  base.name = "base";
  base.direction = {0, 0, 1};
  base.material = g;
  sys.add_wall(base);
  for (int k = 0; k < 5; ++k) sys.add_particle({0.005 * k, 0, 0.01}, {0, 0, -0.1}, {}, 0.002, g);
  formats::VtkSeries vtk(dir.string(), "grains");
  vtk.write_walls(sys, 0.03, 0.0, 0.1);
  for (int f = 0; f < 3; ++f) {
    sys.run(10);
    vtk.write_frame(sys);
  }
  std::ifstream pvd(dir / "grains.pvd");
  std::stringstream ss;
  ss << pvd.rdbuf();
  for (int f = 0; f < 3; ++f) EXPECT_NE(ss.str().find("file=\"grains_" + std::to_string(f) + ".vtp\""), std::string::npos);
  std::ifstream frame(dir / "grains_2.vtp");
  std::stringstream fs2;
  fs2 << frame.rdbuf();
  for (const char* key : {"NumberOfPoints=\"5\"", "Name=\"radius\"", "Name=\"velocity\"", "Name=\"contact_force\"", "Name=\"sleeping\""})
    EXPECT_NE(fs2.str().find(key), std::string::npos) << key;
  EXPECT_TRUE(fs::exists(dir / "walls.vtp"));
  fs::remove_all(dir);
}


// A size distribution (truncated normal, +-2 sd) and Poisson arrivals.
TEST(StepFilling, PolydisperseGrainsFromAFluctuatingDischarge) {
  const Experiment e = load_experiment_text(
      tiny_text(), "tiny.yaml",
      {"protocol.steps=1", "protocol.waiting_time=0.05", "protocol.averaging_window=0.01", "particles.diameter_sd=0.0002"});
  EXPECT_TRUE(e.hopper.poisson_arrivals);  // the default
  const RealizationResult r = run_realization(e, 0, 1);
  ASSERT_EQ(r.steps.size(), 1u);
  EXPECT_EQ(r.steps[0].grains, 40);
  const double m = e.particle_mass();
  const double lo = m * std::pow(0.0016 / 0.002, 3), hi = m * std::pow(0.0024 / 0.002, 3);
  EXPECT_GT(r.steps[0].loaded_mass_kg, 40 * lo);
  EXPECT_LT(r.steps[0].loaded_mass_kg, 40 * hi);
  EXPECT_NE(r.steps[0].loaded_mass_kg, 40 * m);  // sizes really vary
  EXPECT_LT(experiment_timestep(e), experiment_timestep(load_experiment_text(tiny_text(), "tiny.yaml")));  // smallest grain sets dt
}


// The quiet-window fast-forward on the tiny experiment: once the bed is at
// rest the DEM stops, and the step values equal those of the fully integrated
// window (same trajectory up to the quiet point) within 1e-3 of the weight.
// Sleeping is on in both: the bed then rests with v = 0 in both runs, so the
// second step starts from the same state (without it the skipped 0.03 s of
// slow creep makes step 2 another realization, as docs/performance.md says).
TEST(StepFilling, FastForwardMatchesTheIntegratedWindow) {
  const std::vector<std::string> set = {
      "protocol.steps=2", "protocol.waiting_time=0.6", "protocol.averaging_window=0.2", "shortcuts.sleeping=true",
      "sensors.paths=[{name: wall, wall: tube, direction: up, resolution: 0}, {name: base, wall: base, direction: down, resolution: 0}]"};
  Experiment ff = load_experiment_text(tiny_text(), "tiny.yaml", set);
  Experiment brute = ff;  // the other shortcuts on in both: same trajectory up to the quiet point
  brute.shortcuts.quiet_fast_forward = false;
  const RealizationResult a = run_realization(ff, 0, 1), b = run_realization(brute, 0, 1);
  ASSERT_EQ(a.steps.size(), 2u);
  double skipped = 0.0;
  for (int k = 0; k < 2; ++k) {
    const StepResult &x = a.steps[k], &y = b.steps[k];
    std::printf("step %d: quiet at %.3f s, skipped %.3f s, %lld vs %lld DEM steps; wall %.3e vs %.3e kg, base %.6e vs %.6e kg\n",
                k + 1, x.quiet_at_s, x.skipped_s, x.dem_steps, y.dem_steps, x.dem_wall_force_kg, y.dem_wall_force_kg,
                x.dem_base_force_kg, y.dem_base_force_kg);
    skipped += x.skipped_s;
    EXPECT_LE(x.dem_steps, y.dem_steps);
    EXPECT_NEAR(x.dem_wall_force_kg, y.dem_wall_force_kg, 1e-3 * x.loaded_mass_kg);
    EXPECT_NEAR(x.dem_base_force_kg, y.dem_base_force_kg, 1e-3 * x.loaded_mass_kg);
    // The gauges (noise off) still see the frozen load through the whole window.
    EXPECT_NEAR(x.base_force_kg - x.wall_force_kg, x.loaded_mass_kg, 0.005 * x.loaded_mass_kg + 3e-5);
  }
  // A grain rolling on the flat base keeps a small bed from being quiet in
  // some steps; in this realization the second step is quiet at 0.57 s of
  // its 0.64 s and the rest is skipped.
  EXPECT_GT(skipped, 0.05) << "the bed never got quiet";
}


// An existing result directory is not overwritten without --force.
TEST(StepFilling, ExistingOutputDirectoryNeedsForce) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("rig_force_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  { std::ofstream(dir / "steps.csv") << "old results\n"; }
  const fs::path log = fs::temp_directory_path() / ("rig_force_" + std::to_string(::getpid()) + ".log");
  const std::string base = std::string(RIG_BINARY) + " run " + RIG_TEST_DATA + "/experiments/tiny.yaml --out " + dir.string() +
                           " -q -j 1 --set protocol.steps=1 --set protocol.waiting_time=0.05 --set protocol.averaging_window=0.01";
  const int rc = std::system((base + " > " + log.string() + " 2>&1").c_str());
  ASSERT_TRUE(WIFEXITED(rc));
  EXPECT_EQ(WEXITSTATUS(rc), 2);
  std::ifstream in(log);
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_NE(ss.str().find("--force"), std::string::npos) << ss.str();
  std::ifstream old(dir / "steps.csv");
  std::string line;
  std::getline(old, line);
  EXPECT_EQ(line, "old results");  // untouched
  EXPECT_EQ(std::system((base + " --force > " + log.string() + " 2>&1").c_str()), 0);
  fs::remove_all(dir);
  fs::remove(log);
}

std::string read_text(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// steps.csv without the run-time column (the last), which no two runs share.
std::string steps_without_timing(const std::filesystem::path& p) {
  std::istringstream in(read_text(p));
  std::string out;
  for (std::string line; std::getline(in, line);) out += line.substr(0, line.rfind(',')) + "\n";
  return out;
}

// The LVM without its Date and Time header lines (when the record started).
std::string lvm_without_clock(const std::filesystem::path& p) {
  std::istringstream in(read_text(p));
  std::string out;
  for (std::string line; std::getline(in, line);)
    if (line.rfind("Date\t", 0) != 0 && line.rfind("Time\t", 0) != 0) out += line + "\n";
  return out;
}

int count_rows(const std::filesystem::path& steps_csv) {
  std::ifstream f(steps_csv);
  std::string line;
  int rows = -1;  // the header
  while (std::getline(f, line)) ++rows;
  return std::max(rows, 0);
}

// Starts `rig ARGS` in the background; returns its pid.
int spawn(const std::string& args) {
  const std::string cmd = std::string(RIG_BINARY) + args + " > /dev/null 2>&1 & echo $!";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return -1;
  int pid = -1;
  if (std::fscanf(p, "%d", &pid) != 1) pid = -1;
  pclose(p);
  return pid;
}

void wait_for_exit(int pid) {
  for (int k = 0; k < 1200 && ::kill(pid, 0) == 0; ++k) std::this_thread::sleep_for(std::chrono::milliseconds(50));
}

// SIGTERM during a run: the process stops with 130 and the completed steps'
// outputs are written and parse.
TEST(StepFilling, TerminatedRunKeepsCompletedSteps) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("rig_term_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const int pid = spawn(std::string(" run ") + RIG_TEST_DATA + "/experiments/tiny.yaml --out " + dir.string() +
                        " -q -j 1 --brute-force --set protocol.steps=50 --set protocol.step_mass=2.1e-4"
                        " --set protocol.waiting_time=0.05 --set protocol.averaging_window=0.01");
  ASSERT_GT(pid, 0);
  // A step takes well under a second (a few under the sanitizers); terminate
  // after eight seconds.
  std::this_thread::sleep_for(std::chrono::seconds(8));
  ASSERT_EQ(::kill(pid, SIGTERM), 0);
  wait_for_exit(pid);
  const int rows = count_rows(dir / "steps.csv");
  EXPECT_GE(rows, 1);
  EXPECT_LT(rows, 50);  // it really stopped early
  EXPECT_TRUE(fs::exists(dir / "summary.csv"));
  const auto lvm = formats::read_lvm((dir / "realization_1" / "acquisition.lvm").string());
  EXPECT_FALSE(lvm.segments.empty());
  fs::remove_all(dir);
}

// SIGKILL in the middle of a step (with checkpoints inside steps every 0.2 s)
// and SIGTERM: every completed step's outputs are on disk and readable, and
// `rig run --resume` finishes the run with results identical to an
// uninterrupted one (bit for bit: the same thread count).
TEST(StepFilling, KilledRunResumesBitForBit) {
  namespace fs = std::filesystem;
  const fs::path base = fs::temp_directory_path() / ("rig_kill_" + std::to_string(::getpid()));
  fs::remove_all(base);
  const std::string args = std::string(" run ") + RIG_TEST_DATA +
                           "/experiments/tiny.yaml -q -j 1 --set protocol.steps=5 --set protocol.waiting_time=0.05"
                           " --set protocol.averaging_window=0.01 --checkpoint-every 0.2"
                           " --set protocol.pour_height_above_surface=0.02";  // a resumed pour keeps its step's height
  const fs::path whole = base / "whole";
  ASSERT_EQ(std::system((std::string(RIG_BINARY) + args + " --out " + whole.string() + " > /dev/null 2>&1").c_str()), 0);
  const std::string whole_steps = steps_without_timing(whole / "steps.csv");

  for (const int sig : {SIGKILL, SIGTERM}) {
    SCOPED_TRACE(sig == SIGKILL ? "SIGKILL" : "SIGTERM");
    const fs::path killed = base / (sig == SIGKILL ? "killed" : "terminated");
    const int pid = spawn(args + " --out " + killed.string());
    ASSERT_GT(pid, 0);
    // Two steps written, then a little into the next one.
    for (int k = 0; k < 2400 && count_rows(killed / "steps.csv") < 2; ++k) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    ASSERT_EQ(::kill(pid, sig), 0);
    wait_for_exit(pid);
    const int done = count_rows(killed / "steps.csv");
    ASSERT_GE(done, 2);
    EXPECT_LT(done, 5) << "the run finished before the signal: the test shows nothing";

    // What is on disk is valid: the completed steps, readable, already final.
    const auto lvm = formats::read_lvm((killed / "realization_1" / "acquisition.lvm").string());
    EXPECT_FALSE(lvm.segments.empty());
    const auto ck = formats::read_checkpoint((killed / "realization_1" / "checkpoint.h5").string());
    // The checkpoint is written last after a step, so a kill between the two
    // leaves it one step behind steps.csv (the resume then redoes that part).
    const int saved = static_cast<int>(checkpoint_steps(ck).size());
    EXPECT_TRUE(saved == done || saved == done - 1) << saved << " steps in the checkpoint, " << done << " in steps.csv";
    const std::string part = steps_without_timing(killed / "steps.csv");
    EXPECT_EQ(whole_steps.substr(0, part.size()), part);

    const std::string resume = std::string(RIG_BINARY) + " run --resume " + killed.string() + " -q > /dev/null 2>&1";
    ASSERT_EQ(std::system(resume.c_str()), 0);
    EXPECT_EQ(steps_without_timing(killed / "steps.csv"), whole_steps);
    EXPECT_EQ(read_text(killed / "summary.csv"), read_text(whole / "summary.csv"));
    for (const char* f : {"truth.csv", "acquisition.csv"})
      EXPECT_EQ(read_text(killed / "realization_1" / f), read_text(whole / "realization_1" / f)) << f;
    EXPECT_EQ(lvm_without_clock(killed / "realization_1" / "acquisition.lvm"),
              lvm_without_clock(whole / "realization_1" / "acquisition.lvm"));
    if (sig == SIGTERM) {
      // Resuming a finished run changes nothing.
      ASSERT_EQ(std::system(resume.c_str()), 0);
      EXPECT_EQ(steps_without_timing(killed / "steps.csv"), whole_steps);
    }
  }
  fs::remove_all(base);
}

TEST(StepFilling, ResumeRefusesWhatIsNotAResultDirectory) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("rig_noresume_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string out = (dir / "msg.txt").string();
  auto run = [&](const std::string& args) {
    const int rc = std::system((std::string(RIG_BINARY) + " run " + args + " > " + out + " 2>&1").c_str());
    return std::make_pair(WEXITSTATUS(rc), read_text(out));
  };
  auto [rc, msg] = run("--resume " + dir.string());
  EXPECT_NE(rc, 0);
  EXPECT_NE(msg.find("experiment.yaml"), std::string::npos) << msg;
  std::tie(rc, msg) = run(std::string(RIG_TEST_DATA) + "/experiments/tiny.yaml --resume " + dir.string());
  EXPECT_NE(rc, 0);
  EXPECT_NE(msg.find("give no file"), std::string::npos) << msg;
  fs::remove_all(dir);
}

// A checkpoint names its experiment in the resolved YAML of the build that
// wrote it, and the numerics it ran with. Another layout of the same
// experiment (an earlier build's writer) resumes; other numerics resume with a
// note; another experiment is refused.
TEST(StepFilling, ResumeJudgesTheCheckpointsExperimentByContentNotLayout) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("rig_layout_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const std::string run = std::string(RIG_BINARY) + " run " + RIG_TEST_DATA +
                          "/experiments/tiny.yaml -q -j 1 --set protocol.steps=1 --set protocol.waiting_time=0.05"
                          " --set protocol.averaging_window=0.01 --out " + dir.string() + " > /dev/null 2>&1";
  ASSERT_EQ(std::system(run.c_str()), 0);
  const std::string ck = (dir / "realization_1" / "checkpoint.h5").string();
  std::map<std::string, std::string> attrs;
  const common::StateArchive state = formats::read_checkpoint(ck, &attrs);
  const std::string resolved = attrs["experiment"];
  // The numerics the run resolved are on record with it.
  EXPECT_NE(attrs["numerics"].find("dt "), std::string::npos) << attrs["numerics"];
  EXPECT_NE(attrs["numerics"].find("team of 1"), std::string::npos) << attrs["numerics"];
  // The same content in yaml-cpp's own block layout, every flow map unfolded.
  YAML::Emitter relaid;
  relaid << YAML::Load(resolved);
  ASSERT_NE(std::string(relaid.c_str()), resolved);
  attrs["experiment"] = "# an earlier build's layout\n" + std::string(relaid.c_str()) + "\n";
  formats::write_checkpoint(ck, state, attrs);
  const std::string resume = std::string(RIG_BINARY) + " run --resume " + dir.string() + " -q > " + (dir / "msg.txt").string() + " 2>&1";
  EXPECT_EQ(WEXITSTATUS(std::system(resume.c_str())), 0) << read_text(dir / "msg.txt");
  // Other numerics (another machine's kernel width): resumed, with a note saying so.
  const std::string numerics = attrs["numerics"];
  attrs["numerics"] = "dt 1e-07 s (stable bound 1e-06 s); law liggghts, 4 contacts at a time (AVX2); team of 2";
  formats::write_checkpoint(ck, state, attrs);
  EXPECT_EQ(WEXITSTATUS(std::system(resume.c_str())), 0) << read_text(dir / "msg.txt");
  EXPECT_NE(read_text(dir / "msg.txt").find("was run with the numerics"), std::string::npos) << read_text(dir / "msg.txt");
  attrs["numerics"] = numerics;
  // Another experiment: a different step mass.
  std::string other = resolved;
  const auto at = other.find("step_mass: ");
  ASSERT_NE(at, std::string::npos);
  other.insert(at + 11, "1");
  attrs["experiment"] = other;
  formats::write_checkpoint(ck, state, attrs);
  EXPECT_NE(WEXITSTATUS(std::system(resume.c_str())), 0);
  EXPECT_NE(read_text(dir / "msg.txt").find("another experiment"), std::string::npos) << read_text(dir / "msg.txt");
  fs::remove_all(dir);
}

// A load path's role comes from the wall it reads, not from its name: the
// paths renamed, steps.csv reports the same wall and base forces, and the
// base plate's path starts from the base's defaults (its 80 Hz mount).
TEST(StepFilling, ALoadPathsRoleIsItsWallNotItsName) {
  const std::vector<std::string> common = {"protocol.steps=1", "protocol.waiting_time=0.05", "protocol.averaging_window=0.01"};
  auto with = [&](const std::string& paths) {
    std::vector<std::string> sets = common;
    sets.push_back("sensors.paths=" + paths);
    return load_experiment_text(tiny_text(), "tiny.yaml", sets);
  };
  const Experiment named = with("[{name: wall, wall: tube}, {name: base, wall: base}]");
  const Experiment renamed = with("[{name: tube gauges, wall: tube}, {name: plate, wall: base}]");
  EXPECT_EQ(renamed.sensors.paths[1].path.role(), rig::PathRole::Base);
  EXPECT_DOUBLE_EQ(renamed.sensors.paths[1].path.mount.natural_frequency, named.sensors.paths[1].path.mount.natural_frequency);
  EXPECT_DOUBLE_EQ(renamed.sensors.paths[1].path.mount.natural_frequency, 80.0);
  EXPECT_DOUBLE_EQ(renamed.sensors.paths[1].resolution_kg, 0.0023);
  const RealizationResult a = run_realization(named, 0, 1), b = run_realization(renamed, 0, 1);
  ASSERT_EQ(a.steps.size(), 1u);
  ASSERT_EQ(b.steps.size(), 1u);
  EXPECT_NE(a.steps[0].base_force_kg, 0.0);
  EXPECT_EQ(a.steps[0].wall_force_kg, b.steps[0].wall_force_kg);
  EXPECT_EQ(a.steps[0].base_force_kg, b.steps[0].base_force_kg);
  EXPECT_EQ(a.steps[0].dem_wall_force_kg, b.steps[0].dem_wall_force_kg);
}

// A checkpoint taken inside a step by an earlier build keeps the step's place
// in a layout this build does not read: it is refused, never misread.
TEST(StepFilling, AnEarlierBuildsMidStepCheckpointIsRefused) {
  const Experiment e = load_experiment_text(tiny_text(), "tiny.yaml", {"protocol.steps=2", "protocol.waiting_time=0.05",
                                                                       "protocol.averaging_window=0.01"});
  // The state given to on_step refers to the live record: kept through a file, as rig run keeps it.
  const std::string file = (std::filesystem::temp_directory_path() / ("rig_old_cursor_" + std::to_string(::getpid()) + ".h5")).string();
  RealizationControl c;
  c.on_step = [&](const common::StateArchive& state, const RealizationResult& so_far) {
    if (so_far.steps.size() == 1) formats::write_checkpoint(file, state, {});
  };
  run_realization(e, 0, 1, c);
  common::StateArchive after_step_1 = formats::read_checkpoint(file);
  std::filesystem::remove(file);
  ASSERT_FALSE(checkpoint_inside_step(after_step_1));
  after_step_1.put_value("protocol/cursor", std::int32_t{1});  // where an earlier build kept it
  EXPECT_TRUE(checkpoint_inside_step(after_step_1));
  RealizationControl resume;
  resume.resume = &after_step_1;
  try {
    run_realization(e, 0, 1, resume);
    ADD_FAILURE() << "resumed";
  } catch (const std::runtime_error& err) {
    EXPECT_NE(std::string(err.what()).find("earlier build"), std::string::npos) << err.what();
  }
}

// A numerical failure (here the overlap guard, set strict) stops the run with
// exit code 3, a message naming the contact, and the state and diagnostics
// beside the outputs.
TEST(StepFilling, NumericalFailureLeavesStateAndDiagnostics) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("rig_fail_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const std::string cmd = std::string(RIG_BINARY) + " run " + RIG_TEST_DATA + "/experiments/tiny.yaml -q -j 1 --out " +
                          dir.string() + " --set protocol.steps=2 --set protocol.waiting_time=0.05"
                          " --set protocol.averaging_window=0.01 --set numerics.max_overlap=0.002 > " +
                          (dir.string() + ".txt") + " 2>&1";
  const int rc = std::system(cmd.c_str());
  EXPECT_EQ(WEXITSTATUS(rc), 3);
  const std::string msg = read_text(dir.string() + ".txt");
  EXPECT_NE(msg.find("excessive overlap"), std::string::npos) << msg;
  EXPECT_NE(msg.find("limit 0.2%"), std::string::npos) << msg;
  const fs::path r = dir / "realization_1";
  EXPECT_NE(read_text(r / "failure.txt").find("DEM step"), std::string::npos);
  const auto state = formats::read_checkpoint((r / "failure_state.h5").string());
  EXPECT_TRUE(state.has("dem/grains/x"));
  EXPECT_TRUE(fs::exists(r / "failure_0.vtp"));
  fs::remove_all(dir);
  fs::remove(dir.string() + ".txt");
}

}  // namespace
