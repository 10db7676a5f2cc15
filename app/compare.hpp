// `rig compare`: lab strain-gauge logs against a simulation result, both
// through the same step processing (sensors/step_analysis).
#pragma once
#include <string>
#include <vector>

#include "lab_formats/lvm.hpp"

namespace rig_app {

struct CompareOptions {
  std::vector<std::string> logs;  // lab logs, one per realization (LVM or catman CSV)
  std::string sim_dir;            // a `rig run` result directory
  std::string out_dir;            // where compare.csv, traces and figures go
  std::vector<int> wall, base;    // 1-based channel numbers of the lab logs (empty: from the names)
  double scale = 1.0;             // kg per unit of the lab channels
  formats::CsvReadOptions csv;    // a catman CSV's separators (0: found from the file)
  double tare_seconds = 0.0;      // >0: tare the lab channels over the first seconds
  double step_mass = 0.0;         // kg; 0: the simulation's
  double averaging = 0.0;         // s; 0: the simulation's
  std::vector<double> starts;     // given pour start times in the lab logs (s); empty: detect
};

int compare(const CompareOptions& o);

}  // namespace rig_app
