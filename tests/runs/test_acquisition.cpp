// End to end through `rig run`: a small pour recorded by the virtual lab. The
// LabVIEW file reads back, the base path's settled value is the DEM's (the
// chain's calibration is right), and the unloaded noise has the set resolution.
#include <gtest/gtest.h>

#include <complex>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <H5Cpp.h>

#include "lab_formats/lvm.hpp"
#include "sensors/signal.hpp"

namespace fs = std::filesystem;

namespace {

// gauges: each path's strain gauges (0: the default, two).
std::string scene(double wall_res, double base_res, bool steps = false, int wall_gauges = 0, int base_gauges = 0) {
  auto count = [](int g) { return g > 0 ? ", gauges: " + std::to_string(g) : std::string(); };
  std::ostringstream s;
  s << R"(scene:
  duration: 0.25
  gravity: [0, 0, -9.81]
materials:
  glass: {youngs_modulus: 10.0e9, poisson_ratio: 0.2, density: 2500}
  steel: {youngs_modulus: 200.0e9, poisson_ratio: 0.3, density: 7800}
  pmma:  {youngs_modulus: 3.0e9, poisson_ratio: 0.4, density: 1180}
interactions:
  - {between: [glass, glass], friction: 0.4, restitution: 0.3}
  - {between: [glass, steel], friction: 0.45, restitution: 0.3}
  - {between: [glass, pmma], friction: 0.3, restitution: 0.3}
walls:
  - {name: base, type: plane, point: [0, 0, 0], normal: [0, 0, 1], material: steel}
  - {name: tube, type: cylinder, point: [0, 0, 0], axis: [0, 0, 1], radius: 0.026, material: pmma, axial_extent: [0.0005, 0.3]}
fill:
  - {count: 60, radius: 0.002, material: glass, center: [0, 0], region_radius: 0.024, z_min: 0.002, z_max: 0.02, seed: 3}
sensors:
  pre_record: 1.0
  tare: 0.5
  paths:
    - {name: wall, wall: tube, direction: up, resolution: )" << wall_res << count(wall_gauges) << R"(}
    - {name: base, wall: base, direction: down, resolution: )" << base_res << count(base_gauges) << R"(}
)";
  if (steps)  // a narrow column, so that the grains press on the tube
    s << R"(  steps:
    - {start: 0.0, average_from: 0.15, end: 0.25}
  layers: {wall: tube, thickness: 0.004, count: 10}
)";
  return s.str();
}

fs::path run(const std::string& text, const std::string& tag) {
  const fs::path dir = fs::temp_directory_path() / ("rig_acq_" + tag + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  { std::ofstream(dir / "scene.yaml") << text; }
  const std::string cmd = std::string(RIG_BINARY) + " run " + (dir / "scene.yaml").string() + " --out " +
                          (dir / "out").string() + " -q -j 1 >" + (dir / "log.txt").string() + " 2>&1";
  EXPECT_EQ(std::system(cmd.c_str()), 0);
  return dir;
}

TEST(Acquisition, SettledBaseReadsTheBedMassThroughTheWholeChain) {
  const fs::path dir = run(scene(0.0, 0.0), "exact");
  const auto lvm = formats::read_lvm((dir / "out" / "acquisition.lvm").string());
  ASSERT_EQ(lvm.segments.size(), 1u);
  const auto& ch = lvm.segments[0].channels;
  ASSERT_EQ(ch.size(), 6u);
  EXPECT_EQ(ch[5].name, "base");
  const std::size_t n = ch[5].y.size();
  EXPECT_EQ(n, 2500u);  // 1 s of pre-record and the 0.25 s scene, every sample period
  const double bed = 60 * 2500.0 * 4.0 / 3.0 * M_PI * 8e-9;  // kg
  const double base = sensors::mean(ch[5].y, n - 100), wall = sensors::mean(ch[2].y, n - 100);
  std::printf("settled: base %.6f kg + wall %.6f kg, bed %.6f kg\n", base, wall, bed);
  // The grains rest on the base (a single layer): it reads the bed mass within
  // two ADC steps (1.5e-5 kg each) and the mount's last ring-down.
  EXPECT_NEAR(base + wall, bed, 1e-4);
  // Before the pour both paths read zero (tared, no noise).
  EXPECT_NEAR(sensors::mean(ch[5].y, 0, 1900), 0.0, 2e-5);
  fs::remove_all(dir);
}

TEST(Acquisition, UnloadedPathsShowTheConfiguredResolution) {
  const fs::path dir = run(scene(0.001, 0.0023), "noise");
  const auto lvm = formats::read_lvm((dir / "out" / "acquisition.lvm").string());
  const auto& ch = lvm.segments.at(0).channels;
  const double wall = sensors::standard_deviation(ch[2].y, 0, 2000), base = sensors::standard_deviation(ch[5].y, 0, 2000);
  std::printf("unloaded 1 s: wall std %.5f kg (0.001), base std %.5f kg (0.0023)\n", wall, base);
  EXPECT_NEAR(wall, 0.001, 0.15 * 0.001);  // 1 s of record: the 1/f part adds scatter
  EXPECT_NEAR(base, 0.0023, 0.15 * 0.0023);
  fs::remove_all(dir);
}

// The mains is one source: every gauge's 50 Hz line has the same phase, so a
// path (gauge 1 + gauge 2) carries the sum of their lines, never a random
// cancellation. Over the unloaded first second the white noise blurs each
// line's amplitude (about 1.9e-4 kg) by about 2e-5 kg, its phase by 0.1 rad.
TEST(Acquisition, EveryGaugeHearsTheSameMains) {
  const fs::path dir = run(scene(0.001, 0.0023), "mains");
  const auto lvm = formats::read_lvm((dir / "out" / "acquisition.lvm").string());
  const auto& ch = lvm.segments.at(0).channels;
  auto line = [&](std::size_t c) {  // the 50 Hz component of channel c over samples [0, 2000)
    double re = 0.0, im = 0.0;
    for (std::size_t i = 0; i < 2000; ++i) {
      const double a = 2.0 * M_PI * 50.0 * static_cast<double>(i) / 2000.0;
      re += ch[c].y[i] * std::cos(a);
      im += ch[c].y[i] * std::sin(a);
    }
    return std::complex<double>(re, im) * (2.0 / 2000.0);
  };
  const auto w1 = line(0), w2 = line(1), w = line(2), b1 = line(3), b2 = line(4), b = line(5);
  std::printf("50 Hz: wall gauges %.2e, %.2e, path %.2e kg; base gauges %.2e, %.2e, path %.2e kg\n", std::abs(w1), std::abs(w2),
              std::abs(w), std::abs(b1), std::abs(b2), std::abs(b));
  for (const auto& g : {w2, b1, b2}) EXPECT_LT(std::abs(std::arg(g / w1)), 0.35);
  EXPECT_NEAR(std::abs(w), std::abs(w1) + std::abs(w2), 0.15 * std::abs(w));
  EXPECT_NEAR(std::abs(b), std::abs(b1) + std::abs(b2), 0.15 * std::abs(b));
  fs::remove_all(dir);
}

// A path's gauges share its load equally and their noise sums to its
// resolution, however many there are: one on the wall, three on the base.
TEST(Acquisition, AnyNumberOfGaugesSharesThePathsLoadAndResolution) {
  const fs::path exact = run(scene(0.0, 0.0, false, 1, 3), "gauges_exact");
  const auto lvm = formats::read_lvm((exact / "out" / "acquisition.lvm").string());
  const auto& ch = lvm.segments.at(0).channels;
  ASSERT_EQ(ch.size(), 6u);  // wall gauge 1, wall, base gauges 1-3, base
  EXPECT_EQ(ch[0].name, "wall gauge 1");
  EXPECT_EQ(ch[1].name, "wall");
  EXPECT_EQ(ch[2].name, "base gauge 1");
  EXPECT_EQ(ch[4].name, "base gauge 3");
  EXPECT_EQ(ch[5].name, "base");
  const std::size_t n = ch[5].y.size();
  const double bed = 60 * 2500.0 * 4.0 / 3.0 * M_PI * 8e-9;  // kg
  const double base = sensors::mean(ch[5].y, n - 100), wall = sensors::mean(ch[1].y, n - 100);
  std::printf("1 + 3 gauges, settled: base %.6f kg + wall %.6f kg, bed %.6f kg\n", base, wall, bed);
  EXPECT_NEAR(base + wall, bed, 1e-4);  // as with two gauges each (SettledBaseReadsTheBedMassThroughTheWholeChain)
  // Each base gauge carries a third of the bed (within two of its ADC steps).
  for (int g = 2; g < 5; ++g) EXPECT_NEAR(sensors::mean(ch[g].y, n - 100), base / 3.0, 3e-5);
  fs::remove_all(exact);
  const fs::path noisy = run(scene(0.001, 0.0023, false, 1, 3), "gauges_noise");
  const auto lvm_n = formats::read_lvm((noisy / "out" / "acquisition.lvm").string());
  const auto& cn = lvm_n.segments.at(0).channels;
  const double ws = sensors::standard_deviation(cn[1].y, 0, 2000), bs = sensors::standard_deviation(cn[5].y, 0, 2000);
  std::printf("1 + 3 gauges, unloaded 1 s: wall std %.5f kg (0.001), base std %.5f kg (0.0023)\n", ws, bs);
  EXPECT_NEAR(ws, 0.001, 0.15 * 0.001);  // as UnloadedPathsShowTheConfiguredResolution
  EXPECT_NEAR(bs, 0.0023, 0.15 * 0.0023);
  fs::remove_all(noisy);
}

TEST(Acquisition, AWrongWallNameIsRefusedBeforeTheRun) {
  std::string text = scene(0.001, 0.0023);
  text.replace(text.find("wall: tube"), 10, "wall: tub3");
  const fs::path dir = fs::temp_directory_path() / ("rig_acq_bad_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  { std::ofstream(dir / "scene.yaml") << text; }
  const std::string cmd = std::string(RIG_BINARY) + " run " + (dir / "scene.yaml").string() + " --out " +
                          (dir / "out").string() + " -q >" + (dir / "log.txt").string() + " 2>&1";
  EXPECT_NE(std::system(cmd.c_str()), 0);
  std::ifstream in(dir / "log.txt");
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_NE(ss.str().find("reads wall 'tub3'"), std::string::npos) << ss.str();
  EXPECT_FALSE(fs::exists(dir / "out"));
  fs::remove_all(dir);
}

}  // namespace

namespace {

// run.h5 has the documented H5MD-like layout and the same numbers as the LVM.
TEST(Acquisition, RunArchiveHasTheDocumentedLayout) {
  const fs::path dir = run(scene(0.001, 0.0023), "h5");
  H5::H5File f((dir / "out" / "run.h5").string(), H5F_ACC_RDONLY);
  H5::Attribute version = f.openGroup("h5md").openAttribute("version");
  int v[2] = {0, 0};
  version.read(H5::PredType::NATIVE_INT, v);
  EXPECT_EQ(v[0], 1);
  const auto lvm = formats::read_lvm((dir / "out" / "acquisition.lvm").string());
  const auto& ch = lvm.segments.at(0).channels;
  for (const char* path : {"wall", "base"}) {
    for (const char* obs : {"truth", "mount", "gauge_1", "gauge_2", "lab"}) {
      H5::DataSet d = f.openDataSet(std::string("observables/") + path + "/" + obs + "/value");
      hsize_t n = 0;
      d.getSpace().getSimpleExtentDims(&n);
      EXPECT_EQ(n, ch[0].y.size()) << path << "/" << obs;
      std::string unit;
      H5::Attribute u = d.openAttribute("unit");
      u.read(u.getStrType(), unit);
      EXPECT_EQ(unit, std::string(obs) == "truth" || std::string(obs) == "mount" ? "N" : "kg");
    }
  }
  // The lab value in the archive is the LVM's to the LVM's 6 decimals.
  H5::DataSet lab = f.openDataSet("observables/base/lab/value");
  std::vector<double> values(ch[5].y.size());
  lab.read(values.data(), H5::PredType::NATIVE_DOUBLE);
  for (std::size_t k = 0; k < values.size(); k += 97) EXPECT_NEAR(values[k], ch[5].y[k], 6e-7) << k;
  std::string scene_text;
  H5::Attribute s = f.openGroup("parameters").openAttribute("scene");
  s.read(s.getStrType(), scene_text);
  EXPECT_NE(scene_text.find("sensors:"), std::string::npos);
  fs::remove_all(dir);
}

}  // namespace

namespace {

// Step markers: the step channel and comments in the LVM, the step summary in
// run.h5, and the layer-resolved wall force adding up to the wall's own tally
// over the averaging window (every grain touching the tube lies in the 10 layers).
TEST(Acquisition, StepsAreMarkedSummarisedAndResolvedByLayer) {
  std::string text = scene(0.0, 0.0, true);
  auto swap = [&](const std::string& from, const std::string& to) { text.replace(text.find(from), from.size(), to); };
  swap("radius: 0.026", "radius: 0.012");
  swap("region_radius: 0.024, z_min: 0.002, z_max: 0.02", "region_radius: 0.0098, z_min: 0.002, z_max: 0.05");
  const fs::path dir = run(text, "steps");
  const auto lvm = formats::read_lvm((dir / "out" / "acquisition.lvm").string());
  const auto& seg = lvm.segments.at(0);
  ASSERT_EQ(seg.channels.size(), 7u);
  EXPECT_EQ(seg.channels[6].name, "step");
  EXPECT_EQ(seg.channels[6].y[1999], 0.0);
  EXPECT_EQ(seg.channels[6].y[2000], 1.0);
  EXPECT_NE(seg.comments[2000].find("step 1: pour starts"), std::string::npos) << seg.comments[2000];
  EXPECT_NE(seg.comments[2300].find("step 1: averaging window"), std::string::npos) << seg.comments[2300];
  // A step that runs to the scene's end keeps its last sample and its end
  // mark (the DEM stops up to one step short of the duration).
  ASSERT_EQ(seg.channels[6].y.size(), 2500u);
  EXPECT_NE(seg.comments[2499].find("step 1: ends"), std::string::npos) << seg.comments[2499];
  H5::H5File f((dir / "out" / "run.h5").string(), H5F_ACC_RDONLY);
  auto read = [&](const std::string& name) {
    H5::DataSet d = f.openDataSet(name);
    hsize_t dims[2] = {0, 1};
    const int rank = d.getSpace().getSimpleExtentDims(dims);
    std::vector<double> v(dims[0] * (rank == 2 ? dims[1] : 1));
    d.read(v.data(), H5::PredType::NATIVE_DOUBLE);
    return v;
  };
  const auto base_mean = read("observables/steps/base_lab_mean"), base_truth = read("observables/steps/base_truth_mean");
  ASSERT_EQ(base_mean.size(), 1u);
  // The lab's record lags the truth by the module's 19.2 ms while the bed
  // still settles, so the two window means differ a little.
  EXPECT_NEAR(base_mean[0], base_truth[0], 2.5e-4);
  const auto layers = read("observables/steps/layer_z_force");
  ASSERT_EQ(layers.size(), 10u);
  double sum = 0.0;
  for (double v : layers) sum += v;
  const auto wall_truth = read("observables/steps/wall_truth_mean");
  std::printf("layers sum %.6e N, wall truth %.6e N\n", sum, wall_truth[0] * 9.81);
  // Same window up to its last, incomplete sample period (1 of 200), within
  // 0.2% of the bed's weight: the vertical wall share of such a small bed can
  // be near zero in a given realization (see docs/verification.md), so a
  // tolerance relative to it alone would be meaningless.
  EXPECT_NEAR(sum, wall_truth[0] * 9.81, 0.002 * base_truth[0] * 9.81);
  const auto radial = read("observables/steps/layer_radial_force");
  double radial_sum = 0.0;
  for (double v : radial) {
    EXPECT_GE(v, 0.0);  // grains push outwards
    radial_sum += v;
  }
  EXPECT_GT(radial_sum, 1e-4);  // the tube does carry the bed's side load
  fs::remove_all(dir);
}

}  // namespace
