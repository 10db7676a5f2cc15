// The virtual lab acquisition: each load path (tube wall, base plate) reads its
// DEM wall tally every step through its mount and is recorded by two
// symmetric strain gauges at the sample rate, after an unloaded pre-record
// during which the channels are tared, as the lab does before pouring.
// Its record is written as the lab's files by formats/acquisition_files.hpp.
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "common/yaml_reader.hpp"
#include "rig/acquisition_spec.hpp"
#include "rig/load_path.hpp"
#include "sensors/strain_gauge.hpp"
#include "sim/dem_system.hpp"

namespace rig {

// A stretch of one load path's record as the files show it.
struct PathRecord {
  std::string name;
  std::vector<double> truth_n;                 // DEM load per sample period, N
  std::vector<double> mount_n;                 // mount reading per sample period, N
  sensors::GaugeRecord gauge[2];               // tared values, ADC codes (clipped: in this stretch)
  std::vector<double> value_kg;                // the lab's path value: gauge 1 + gauge 2, kg
};

struct StepSummary {
  int index = 0;  // 1-based
  StepWindow window;
  std::vector<double> lab_mean_kg, lab_sd_kg, truth_mean_kg;  // per path, over the averaging window
  std::vector<double> layer_z_force, layer_normal_force;      // N per layer (empty without layers)
};

// What a load path's gauge chains need to turn its record into readings.
struct PathChannels {
  std::string name;
  std::shared_ptr<const SampleStore> record;  // LoadPathRecorder's columns
  sensors::GaugeSpec gauge[2];
  common::Xoshiro256 rng[2]{common::Xoshiro256(0), common::Xoshiro256(0)};
  sensors::AntiAliasing anti_aliasing;  // the path's filter (its DC gain, the noise's shape)
  double tare_kg[2] = {0, 0};       // set by finish()
  std::size_t clipped[2] = {0, 0};  // over the whole record, set by finish()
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
  double tare(std::size_t path, int gauge) const { return tare_[2 * path + gauge]; }  // kg

 private:
  const AcquisitionResult& result_;
  std::size_t block_, rows_, first_ = 0, next_ = 0;
  std::vector<sensors::GaugeChain> chains_;  // 2 per path
  std::vector<double> tare_;
  std::vector<double> raw_, half_;  // the block's record rows; each gauge's load (half the path's)
};

class Acquisition {
 public:
  Acquisition(AcquisitionSpec spec, const sim::DemSystem& sys);
  void after_step(const sim::DemSystem& sys);  // feed with every DEM step
  // A quiet interval of `duration` after the DEM's current time, with every
  // wall force frozen at its present value (the fast-forward of a bed at rest);
  // the mounts ring down and the gauges record as in a live window.
  void hold(const sim::DemSystem& sys, double duration);
  // Marks the end of filling step `index` (0-based): its window means use
  // only samples completed by now, so a step's values are final when it ends.
  void end_step(int index);
  // Summarises the steps: runs the gauge chains over the whole record (its
  // tares and clipped counts go into the result).
  // The run has ended (not stopped to resume): each path keeps a last sample
  // that the run's last DEM step left short (LoadPathRecorder::end_record).
  void end_record(double max_gap);
  AcquisitionResult finish() const;
  // Keeps each load path's record in `dir`/.record_<path>.f8 (see
  // SampleStore); with `resume`, the files are those of the checkpoint that
  // load() reads next.
  void record_to(const std::string& dir, bool resume);
  static std::string record_file(const std::string& dir, const std::string& path_name);
  // Removes the record files of `spec`'s load paths from `dir` (a finished realization).
  static void remove_record_files(const std::string& dir, const AcquisitionSpec& spec);
  const AcquisitionSpec& spec() const { return spec_; }
  // Samples in the whole planned record (pre-record and every step).
  std::size_t planned_samples() const;
  // The record so far and the layer integrals (for a restart).
  void save(common::StateArchive& a, const std::string& prefix) const;
  void load(const common::StateArchive& a, const std::string& prefix);

 private:
  AcquisitionSpec spec_;
  std::vector<int> wall_index_;
  std::vector<LoadPathRecorder> recorders_;
  std::int64_t start_time_ = 0;
  std::vector<std::int64_t> step_end_samples_;  // per step: samples complete at its end (-1: not ended)
  int layer_wall_ = -1;
  std::vector<std::vector<double>> layer_z_, layer_normal_;  // per step, time integrals
  std::vector<double> layer_time_;
};

}  // namespace rig
