// `rig calibrate`: the sensor and mount parameters of a lab log, written as
// the `sensors:` section of an experiment file.
#pragma once
#include <string>
#include <vector>

#include "lab_formats/lvm.hpp"

namespace rig_app {

struct CalibrateOptions {
  std::string log;                // LVM or catman CSV
  std::string out = "calibration.yaml";
  std::vector<int> wall, base;    // 1-based channels (empty: from the names)
  double scale = 1.0;             // kg per unit
  formats::CsvReadOptions csv;    // a catman CSV's separators (0: found from the file)
  double step_mass = 0.0;         // kg; >0: find the pours (quiet pre-record, ring-downs)
  double quiet_seconds = 0.0;     // >0: the quiet stretch is the first this many seconds
  double step_seconds = 65.0;     // a filling step's length (pour + wait), for finding the pours
  std::vector<std::string> require;  // fields that must be determined (else exit 3), e.g. damping_ratio
};

int calibrate(const CalibrateOptions& o);

}  // namespace rig_app
