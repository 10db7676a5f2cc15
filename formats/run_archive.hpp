// run.h5: the archive of one run, readable by h5py, laid out after the H5MD
// conventions where they fit (groups h5md, parameters, observables; each
// observable a group with a `value` dataset and fixed-interval `step`/`time`;
// units as `unit` attributes):
//   /h5md                          version [1, 1]; author, creator attributes
//   /parameters                    scene (the scene file text), acquisition settings
//   /observables/<path>/truth      DEM load per sample period, N (before rig and sensors)
//   /observables/<path>/mount      mount reading per sample period, N
//   /observables/<path>/gauge_<k>  calibrated, tared gauge value, kg; adc_code dataset,
//                                  clipped and tare attributes
//   /observables/<path>/lab        the lab's path value (the sum of its gauges), kg
//   /observables/steps             per step: start, average_from, end (s, DEM time),
//                                  <path>_lab_mean, <path>_lab_sd, <path>_truth_mean (kg);
//                                  layer_z_force, layer_radial_force [step][layer] (N,
//                                  averaged over the step's window; layer_thickness attribute)
#pragma once
#include <string>
#include <vector>

#include "rig/acquisition.hpp"

namespace formats {

void write_run_archive(const std::string& path, const rig::AcquisitionSpec& spec, const rig::AcquisitionResult& result,
                       const std::string& scene_text, double dem_timestep);

// Everything the lab's acquisition would have written for a run, into `dir`:
// acquisition.lvm, acquisition.csv, truth.csv (write_acquisition_files) and
// run.h5 with `input_text` (the scene or resolved experiment) as its parameters.
void write_run_files(const std::string& dir, const rig::AcquisitionSpec& spec, const rig::AcquisitionResult& result,
                     const std::string& input_text, double dem_timestep);

}  // namespace formats
