// What an acquisition leaves: each load path's record with its gauges' chains,
// the steps' values, and the replay of the record through the chains, block by
// block (what the files, run.h5 and the step values read).
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "common/random.hpp"
#include "rig/acquisition_spec.hpp"
#include "rig/sample_store.hpp"
#include "sensors/strain_gauge.hpp"

namespace rig {

// A stretch of one load path's record as the files show it.
struct PathRecord {
  std::string name;
  std::vector<double> truth_n;                 // DEM load per sample period, N
  std::vector<double> mount_n;                 // mount reading per sample period, N
  std::vector<sensors::GaugeRecord> gauges;    // tared values, ADC codes (clipped: in this stretch)
  std::vector<double> value_kg;                // the lab's path value: the sum of its gauges, kg
};

struct StepSummary {
  int index = 0;  // 1-based
  StepWindow window;
  std::vector<double> lab_mean_kg, lab_sd_kg, truth_mean_kg;  // per path, over the averaging window
  std::vector<double> layer_z_force, layer_normal_force;      // N per layer (empty without layers)
};

// One strain gauge of a load path: its chain and noise stream, and what
// Acquisition::finish() found over the whole record.
struct GaugeChannel {
  sensors::GaugeSpec spec;
  common::Xoshiro256 rng{0};
  double tare_kg = 0.0;
  std::size_t clipped = 0;
};

// What a load path's gauge chains need to turn its record into readings.
struct PathChannels {
  std::string name;
  std::shared_ptr<const SampleStore> record;  // LoadPathRecorder's columns
  std::vector<GaugeChannel> gauges;     // each carries an equal share of the load
  sensors::AntiAliasing anti_aliasing;  // the path's filter (its DC gain, the noise's shape)
  std::size_t clipped() const {
    std::size_t n = 0;
    for (const GaugeChannel& g : gauges) n += g.clipped;
    return n;
  }
};

// The acquisition's result: the step values, and the record (rows samples per
// path), which RecordReader turns into gauge readings block by block.
struct AcquisitionResult {
  std::vector<PathChannels> paths;
  std::vector<StepSummary> steps;
  std::size_t rows = 0;
  std::size_t tare_samples = 0;
  // Record sample index of a DEM time.
  double pre_record = 0.0, sample_rate = 0.0;
  std::int64_t start_time = 0;  // wall-clock start of the record (Unix time), for the files' headers
  std::size_t sample_of(double dem_time) const;
};

// The record through the gauge chains, from its start, `block_rows` at a
// time: the same readings whatever the block size (each gauge's chain runs
// on from one block to the next).
class RecordReader {
 public:
  explicit RecordReader(const AcquisitionResult& result, std::size_t block_rows = 8192);
  RecordReader(const AcquisitionResult&& result, std::size_t block_rows = 8192) = delete;  // it keeps a reference
  // The next block into `paths` (one PathRecord per load path); false at the end.
  bool next(std::vector<PathRecord>& paths);
  std::size_t first_row() const { return first_; }  // of the block last read
  std::size_t rows() const { return rows_; }
  double tare(std::size_t path, std::size_t gauge) const { return tare_[first_chain_[path] + gauge]; }  // kg

 private:
  const AcquisitionResult& result_;
  std::size_t block_, rows_, first_ = 0, next_ = 0;
  std::vector<sensors::GaugeChain> chains_;  // every path's gauges, path by path
  std::vector<std::size_t> first_chain_;     // per path: its first gauge's chain
  std::vector<double> tare_;
  std::vector<double> raw_, share_;  // the block's record rows; each gauge's load (its share of the path's)
};

}  // namespace rig
