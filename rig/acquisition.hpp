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

class Acquisition {
 public:
  Acquisition(AcquisitionSpec spec, const sim::DemSystem& sys);
  void after_step(const sim::DemSystem& sys);  // feed with every DEM step
  // Runs the gauge chains over the whole record.
  std::vector<PathRecord> finish() const;
  const AcquisitionSpec& spec() const { return spec_; }

  // acquisition.lvm, acquisition.csv (catman) and truth.csv in `dir`.
  static void write(const std::string& dir, const AcquisitionSpec& spec, const std::vector<PathRecord>& records,
                    const std::vector<std::string>& comments);

 private:
  AcquisitionSpec spec_;
  std::vector<int> wall_index_;
  std::vector<LoadPathRecorder> recorders_;
};

}  // namespace rig
