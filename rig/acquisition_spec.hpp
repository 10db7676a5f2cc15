// What the virtual acquisition records and how (the `sensors:` section of an
// experiment): the sample rate, the pre-record and tare, each load path with
// its mount, resolution and gauge chain, the steps' windows, the layers.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "common/fields.hpp"
#include "common/yaml_reader.hpp"
#include "rig/load_path.hpp"
#include "sensors/strain_gauge.hpp"

namespace rig {

struct PathSensors {
  LoadPathSpec path;
  int gauges = 2;                // strain gauges on the path, each carrying an equal share of its load
  double resolution_kg = 0.001;  // std of the 2000 Hz tared signal of the unloaded path (all its gauges)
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

// One of the path's gauges: its bridge, ADC and noise spectrum, the noise at
// resolution / sqrt(gauges) (the path's value sums its gauges' independent
// noise). Unnamed, without mains phases.
sensors::GaugeSpec gauge_spec(const PathSensors& ps);

// Defaults: the paper's rig (wall path on wall `tube`, base path on `base`).
AcquisitionSpec default_acquisition();
// The `sensors:` section's tables: its own keys, each load path's, a path's
// noise, the lab's step windows and the layers.
const common::Section<AcquisitionSpec>& sensors_fields();
const common::Section<PathSensors>& path_fields();
const common::Section<sensors::NoiseSpec>& noise_fields();
const common::Section<StepWindow>& step_window_fields();
const common::Section<LayerSpec>& layer_fields();
// Reads a `sensors:` section (missing keys keep the defaults).
AcquisitionSpec read_acquisition(const common::YamlReader& r, const YAML::Node& node);
// The resolved `sensors:` section, every key written (the noise streams'
// seed and realization are the experiment's).
std::string acquisition_yaml(const AcquisitionSpec& a);

}  // namespace rig
