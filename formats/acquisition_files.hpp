// The lab's files of an emulated run, as its acquisition would have written
// them: acquisition.lvm (LabVIEW), acquisition.csv (catman) and truth.csv (the
// DEM's force per sample, which only a simulation has), streamed from the
// record. The Comment column marks the tare, the DEM start and every step's
// pour, averaging window and end, and a `step` channel carries the step index.
#pragma once
#include <string>

#include "rig/acquisition.hpp"

namespace formats {

void write_acquisition_files(const std::string& dir, const rig::AcquisitionSpec& spec,
                             const rig::AcquisitionResult& result);

}  // namespace formats
