// A long record streams: the 1/f noise is made sample by sample, the gauge
// chain runs on from block to block, and the load paths' record can live in a
// file. Each piece must give what the whole-record computation gives, and the
// noise must keep its spectrum.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "rig/acquisition.hpp"

#include "common/units.hpp"
#include "formats/acquisition_files.hpp"
#include "rig/load_path.hpp"
#include "rig/sample_store.hpp"
#include "sensors/signal.hpp"
#include "sensors/strain_gauge.hpp"

namespace fs = std::filesystem;

namespace {

constexpr double kRate = 2000.0;

fs::path scratch(const std::string& tag) {
  const fs::path dir = fs::temp_directory_path() / ("rig_stream_" + tag + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string file_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The 1/f density sigma^2 / (f ln(nyquist / f_low)) in three decades of the
// band, from a Welch estimate of a 300 s record (averaged over each decade:
// the estimate's own scatter is then a few percent).
TEST(SensorChain, StreamedOneOverFNoiseHasItsLevelAcrossTheBand) {
  const std::size_t n = static_cast<std::size_t>(300 * kRate);
  const double f_low = kRate / n, sigma = 1.0, span = std::log(0.5 * kRate / f_low);
  common::Xoshiro256 rng(7);
  sensors::PinkNoise pink(rng, kRate, f_low, sigma);
  std::vector<double> x(n);
  for (double& v : x) v = pink.next(rng);
  const sensors::Spectrum s = sensors::welch_psd(x, kRate, 16384);
  for (double f0 : {0.5, 5.0, 50.0}) {
    double ratio = 0.0;
    int count = 0;
    for (std::size_t k = 1; k < s.frequency.size(); ++k)
      if (s.frequency[k] >= f0 && s.frequency[k] < 10 * f0) {
        ratio += s.density[k] * s.frequency[k] * span / (sigma * sigma);
        ++count;
      }
    ratio /= count;
    std::printf("density / (sigma^2 / (f ln(f_N / f_low))) over [%g, %g) Hz: %.3f\n", f0, 10 * f0, ratio);
    EXPECT_NEAR(ratio, 1.0, 0.12) << f0;
  }
  EXPECT_EQ(pink.sections(), static_cast<std::size_t>(std::ceil(span / std::log(std::pow(10.0, 1.0 / 3.0)))));
}

sensors::GaugeSpec noisy_gauge() {
  sensors::GaugeSpec g;
  g.name = "test";
  g.noise.sigma = 0.001 * common::kGravity;
  g.noise.drift_per_second = 1e-4;
  return g;
}

// The chain run in blocks of any size is the chain run over the whole record,
// code for code.
TEST(SensorChain, GaugeChainInBlocksEqualsTheWholeRecord) {
  const std::size_t n = 20000;
  std::vector<double> load(n);
  for (std::size_t i = 0; i < n; ++i) load[i] = (i > 5000 ? 2.0 : 0.0) + 0.1 * std::sin(0.01 * i);
  const sensors::GaugeSpec g = noisy_gauge();
  common::Xoshiro256 rng = common::Xoshiro256::stream(3, 0, 1);
  const sensors::AntiAliasing aa = sensors::anti_aliasing(sensors::FilterSpec{}, kRate);  // shaped noise
  ASSERT_FALSE(aa.noise_shaping.empty());
  sensors::GaugeChain whole(g, kRate, aa, rng), pieces(g, kRate, aa, rng);
  std::vector<std::int32_t> code_w(n), code_p(n);
  std::vector<double> value_w(n), value_p(n);
  whole.process(load, code_w, value_w);
  std::size_t at = 0, piece = 1;
  while (at < n) {
    const std::size_t m = std::min(piece, n - at);
    pieces.process(std::span(load).subspan(at, m), std::span(code_p).subspan(at, m), std::span(value_p).subspan(at, m));
    at += m;
    piece = piece * 3 + 1;
  }
  EXPECT_EQ(code_w, code_p);
  EXPECT_EQ(value_w, value_p);
  EXPECT_EQ(whole.clipped(), pieces.clipped());
}

// A load-path record kept in a file reads back as the same record kept in
// memory; a checkpoint of the file's record cuts the file back to it on
// restart, and both records then run on alike.
TEST(LoadPath, RecordOnFileEqualsTheRecordInMemoryAndRestarts) {
  const fs::path dir = scratch("file");
  const std::string file = (dir / "wall.f8").string();
  rig::LoadPathSpec spec;
  spec.name = "wall";
  const sensors::FilterSpec filter;
  rig::LoadPathRecorder memory(spec, kRate, filter), on_file(spec, kRate, filter);
  on_file.record_to(file, false);
  double t = 0.0;
  auto feed = [&](rig::LoadPathRecorder& r, double until, double t0) {
    for (double s = t0; s < until; s += 1e-4) r.add_dem_step(1.0 + std::sin(7.0 * s), 1e-4);
  };
  feed(memory, 12.0, t);
  feed(on_file, 12.0, t);
  ASSERT_GT(memory.samples(), 20000u);  // beyond the rows a file's record holds in memory
  EXPECT_EQ(on_file.samples(), memory.samples());
  EXPECT_EQ(on_file.truth(), memory.truth());
  EXPECT_EQ(on_file.mount_filtered(), memory.mount_filtered());
  common::StateArchive checkpoint;
  on_file.save(checkpoint, "wall/");
  const std::size_t saved = on_file.samples();
  const std::vector<double> saved_filtered = on_file.mount_filtered();
  // The run goes on past the checkpoint (and dies); the restart cuts the file back.
  feed(on_file, 15.0, 12.0);
  rig::LoadPathRecorder restarted(spec, kRate, filter);
  restarted.record_to(file, true);
  restarted.load(checkpoint, "wall/");
  EXPECT_EQ(restarted.samples(), saved);
  EXPECT_EQ(restarted.mount_filtered(), saved_filtered);
  EXPECT_EQ(fs::file_size(file), saved * rig::LoadPathRecorder::kColumns * sizeof(double));
  feed(memory, 15.0, 12.0);
  feed(restarted, 15.0, 12.0);
  EXPECT_EQ(restarted.mount_filtered(), memory.mount_filtered());
  // A file cut short is refused with its name, not read past its end.
  fs::resize_file(file, 1000 * sizeof(double));
  rig::LoadPathRecorder broken(spec, kRate, filter);
  broken.record_to(file, true);
  try {
    broken.load(checkpoint, "wall/");
    ADD_FAILURE() << "a record file shorter than its checkpoint was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("wall.f8"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

// A checkpoint of the earlier layout (the record as three arrays inside the
// checkpoint) still resumes, into a record on file.
TEST(LoadPath, CheckpointWithTheRecordInsideStillLoads) {
  const fs::path dir = scratch("legacy");
  rig::LoadPathSpec spec;
  spec.name = "wall";
  const sensors::FilterSpec filter;
  rig::LoadPathRecorder original(spec, kRate, filter);
  for (double s = 0.0; s < 3.0; s += 1e-4) original.add_dem_step(2.0 + std::cos(5.0 * s), 1e-4);
  common::StateArchive now;
  original.save(now, "wall/");
  common::StateArchive legacy;
  for (const auto& [name, entry] : now.entries())
    if (name != "wall/record" && name != "wall/record_width") legacy.entries()[name] = entry;
  legacy.put("wall/truth", original.truth());
  legacy.put("wall/mount_mean", original.mount_mean());
  legacy.put("wall/mount_filtered", original.mount_filtered());
  rig::LoadPathRecorder resumed(spec, kRate, filter);
  resumed.record_to((dir / "wall.f8").string(), true);
  resumed.load(legacy, "wall/");
  EXPECT_EQ(resumed.samples(), original.samples());
  EXPECT_EQ(resumed.mount_filtered(), original.mount_filtered());
  EXPECT_EQ(resumed.truth(), original.truth());
  EXPECT_EQ(fs::file_size(dir / "wall.f8"), original.samples() * rig::LoadPathRecorder::kColumns * sizeof(double));
  fs::remove_all(dir);
}

// A record built by hand: two load paths with a load step.
rig::AcquisitionResult synthetic_record(std::shared_ptr<rig::SampleStore> wall, std::shared_ptr<rig::SampleStore> base,
                                        std::size_t rows) {
  for (std::size_t i = 0; i < rows; ++i) {
    const double load = i > 4000 ? 0.3 + 0.01 * std::sin(0.003 * i) : 0.0;
    const double w[3] = {load, 0.98 * load, 0.97 * load}, b[3] = {2 * load, 1.9 * load, 1.95 * load};
    wall->append(w);
    base->append(b);
  }
  rig::AcquisitionResult r;
  r.rows = rows;
  r.tare_samples = 1000;
  r.sample_rate = kRate;
  r.pre_record = 2.0;
  r.start_time = 1765800000;  // the header's time stamp, fixed
  for (int q = 0; q < 2; ++q) {
    rig::PathChannels pc;
    pc.name = q == 0 ? "wall" : "base";
    pc.record = q == 0 ? wall : base;
    pc.anti_aliasing = sensors::anti_aliasing(sensors::FilterSpec{}, kRate);
    pc.gauges.resize(2);
    for (int g = 0; g < 2; ++g) {
      pc.gauges[g].spec = noisy_gauge();
      pc.gauges[g].rng = common::Xoshiro256::stream(5, 0, 2 * q + g);
    }
    r.paths.push_back(pc);
  }
  return r;
}

// The readings block by block are the whole-record chain's (what the files
// held before the record streamed), and the written files do not depend on
// where the record lives.
TEST(Acquisition, StreamedReadingsEqualTheWholeRecordChain) {
  const std::size_t rows = 30000;
  const fs::path dir = scratch("reader");
  auto wall = std::make_shared<rig::SampleStore>(3), base = std::make_shared<rig::SampleStore>(3);
  auto wall_f = std::make_shared<rig::SampleStore>(3), base_f = std::make_shared<rig::SampleStore>(3);
  wall_f->use_file((dir / "wall.f8").string());
  base_f->use_file((dir / "base.f8").string());
  const rig::AcquisitionResult in_memory = synthetic_record(wall, base, rows);
  const rig::AcquisitionResult on_file = synthetic_record(wall_f, base_f, rows);
  ASSERT_TRUE(wall_f->on_file());

  std::vector<double> half(rows);
  std::vector<double> row(3);
  for (std::size_t i = 0; i < rows; ++i) {
    wall->read(i, 1, row.data());
    half[i] = 0.5 * row[2];
  }
  common::Xoshiro256 rng = in_memory.paths[0].gauges[1].rng;
  const sensors::GaugeRecord whole =
      sensors::acquire_filtered_gauge(in_memory.paths[0].gauges[1].spec, kRate, half, in_memory.paths[0].anti_aliasing, rng, 0.5);
  for (std::size_t block : {8192u, 777u}) {
    rig::RecordReader reader(on_file, block);
    std::vector<rig::PathRecord> b;
    std::size_t at = 0;
    while (reader.next(b)) {
      ASSERT_EQ(reader.first_row(), at);
      for (std::size_t i = 0; i < b[0].gauges[1].value.size(); ++i, ++at) {
        ASSERT_EQ(b[0].gauges[1].code[i], whole.code[at]) << at;
        ASSERT_EQ(b[0].gauges[1].value[i], whole.value[at]) << at;
      }
    }
    EXPECT_EQ(at, rows);
  }
  rig::AcquisitionSpec spec = rig::default_acquisition();
  spec.tare = 0.5;
  fs::create_directories(dir / "memory");
  fs::create_directories(dir / "file");
  formats::write_acquisition_files((dir / "memory").string(), spec, in_memory);
  formats::write_acquisition_files((dir / "file").string(), spec, on_file);
  for (const char* f : {"acquisition.lvm", "acquisition.csv", "truth.csv"})
    EXPECT_TRUE(file_text(dir / "memory" / f) == file_text(dir / "file" / f)) << f;  // (too long to print)
  EXPECT_GT(fs::file_size(dir / "file" / "acquisition.lvm"), rows * 30);
  {  // truth.csv as printf's "%.6f,%.9e,%.9e,..." writes it
    std::ifstream in(dir / "file" / "truth.csv");
    std::string line;
    std::getline(in, line);
    EXPECT_EQ(line, "time,wall_N,wall_kg,base_N,base_kg");
    for (std::size_t i = 0; i < rows; ++i) {
      ASSERT_TRUE(std::getline(in, line));
      if (i % 997 != 0 && i != rows - 1) continue;
      double w[3], b[3];
      wall->read(i, 1, w);
      base->read(i, 1, b);
      char expect[256];
      std::snprintf(expect, sizeof expect, "%.6f,%.9e,%.9e,%.9e,%.9e", i / kRate, w[0], w[0] / common::kGravity, b[0],
                    b[0] / common::kGravity);
      ASSERT_EQ(line, expect) << i;
    }
  }
  fs::remove_all(dir);
}

}  // namespace
