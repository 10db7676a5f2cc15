// The virtual lab acquisition: each load path (tube wall, base plate) reads its
// DEM wall tally every step through its mount and is recorded by its strain
// gauges (two in the lab, symmetric) at the sample rate, after an unloaded pre-record
// during which the channels are tared, as the lab does before pouring.
// Its result and the replay of its record through the gauge chains are in
// rig/acquisition_record.hpp; the lab's files are written by formats/acquisition_files.hpp.
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "common/yaml_reader.hpp"
#include "rig/acquisition_record.hpp"
#include "rig/acquisition_spec.hpp"
#include "rig/load_path.hpp"
#include "sensors/strain_gauge.hpp"
#include "sim/dem_system.hpp"

namespace rig {

class Acquisition {
 public:
  Acquisition(AcquisitionSpec spec, const sim::DemSystem& sys);
  void after_dem_step(const sim::DemSystem& sys);  // feed with every DEM step
  // A quiet interval of `duration` after the DEM's current time, with every
  // wall force frozen at its present value (the fast-forward of a bed at rest);
  // the mounts ring down and the gauges record as in a live window.
  void hold(const sim::DemSystem& sys, double duration);
  // Marks the end of filling step `index` (0-based): its window means use
  // only samples completed by now, so a step's values are final when it ends.
  void end_fill_step(int index);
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
