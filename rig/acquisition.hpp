// The virtual lab acquisition: each load path (tube wall, base plate) reads its
// DEM wall tally every step through its mount and is recorded by two
// symmetric strain gauges at the sample rate, after an unloaded pre-record
// during which the channels are tared, as the lab does before pouring.
// Writes what the lab's acquisition would have written (LabVIEW .lvm, catman
// CSV) and what only a simulation has (the DEM truth per sample period).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "rig/load_path.hpp"
#include "sensors/lvm.hpp"
#include "sensors/strain_gauge.hpp"
#include "sim/dem_system.hpp"
#include "sim/yaml_input.hpp"

namespace rig {

struct PathSensors {
  LoadPathSpec path;
  double resolution_kg = 0.001;  // std of the 2000 Hz tared signal of the unloaded path (both gauges)
  sensors::BridgeSpec bridge;
  sensors::AdcSpec adc;
  sensors::NoiseSpec noise;      // per gauge; sigma derived from resolution_kg
};

// One filling step as the lab marks it, in DEM time: the pour starts at
// `start`, the step's value is the mean over [average_from, end).
struct StepWindow {
  double start = 0.0, average_from = 0.0, end = 0.0;  // s
};

// Layer-resolved wall force (the paper's Fig. 6): the wall's z-bins, averaged
// over each step's averaging window.
struct LayerSpec {
  std::string wall = "tube";
  double thickness = 0.0;  // m per layer (e.g. one grain diameter); 0 = off
  int count = 0;
};

struct AcquisitionSpec {
  double sample_rate = 2000.0;   // Hz
  std::uint64_t seed = 1;
  std::uint64_t realization = 0;
  double pre_record = 2.0;       // s of unloaded record before the DEM starts
  double tare = 1.0;             // s averaged at the start and subtracted
  sensors::FilterSpec filter;
  std::vector<PathSensors> paths;
  char decimal_separator = ',';  // LabVIEW on a Finnish-locale Windows PC
  char csv_separator = ';';
  std::vector<StepWindow> steps;
  LayerSpec layers;
};

// Defaults: the paper's rig (wall path on wall `tube`, base path on `base`).
AcquisitionSpec default_acquisition();
// Reads an `acquisition:` section (missing keys keep the defaults).
AcquisitionSpec read_acquisition(const sim::YamlReader& r, const YAML::Node& node);

struct PathRecord {
  std::string name;
  std::vector<double> truth_n;                 // DEM load per sample period, N
  std::vector<double> mount_n;                 // mount reading per sample period, N
  sensors::GaugeRecord gauge[2];
  std::vector<double> value_kg;                // the lab's path value: gauge 1 + gauge 2, kg
};

struct StepSummary {
  int index = 0;  // 1-based
  StepWindow window;
  std::vector<double> lab_mean_kg, lab_sd_kg, truth_mean_kg;  // per path, over the averaging window
  std::vector<double> layer_z_force, layer_normal_force;      // N per layer (empty without layers)
};

struct AcquisitionResult {
  std::vector<PathRecord> paths;
  std::vector<StepSummary> steps;
  // Record sample index of a DEM time.
  double pre_record = 0.0, sample_rate = 0.0;
  std::int64_t start_time = 0;  // wall-clock start of the record (Unix time), for the files' headers
  std::size_t sample_of(double dem_time) const;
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
  // Runs the gauge chains over the whole record and summarises the steps.
  AcquisitionResult finish() const;
  const AcquisitionSpec& spec() const { return spec_; }
  // Samples in the whole planned record (pre-record and every step).
  std::size_t planned_samples() const;
  // The record so far and the layer integrals (for a restart).
  void save(sim::StateArchive& a, const std::string& prefix) const;
  void load(const sim::StateArchive& a, const std::string& prefix);

  // acquisition.lvm, acquisition.csv (catman) and truth.csv in `dir`; the
  // Comment column marks the tare, the DEM start and every step's pour,
  // averaging window and end, and a `step` channel carries the step index.
  static void write(const std::string& dir, const AcquisitionSpec& spec, const AcquisitionResult& result);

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
