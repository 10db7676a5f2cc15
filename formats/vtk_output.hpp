// Particle snapshots for ParaView: VTK XML PolyData (.vtp) per frame with
// radius, velocity, contact-force magnitude and sleeping state as point data,
// a .pvd time series that lists them, and the walls as surface geometry.
#pragma once
#include <string>
#include <vector>

#include "sim/dem_system.hpp"

namespace formats {

using sim::DemSystem;

class VtkSeries {
 public:
  // Frames go to dir/<stem>_<k>.vtp, the series to dir/<stem>.pvd, walls to dir/walls.vtp.
  VtkSeries(std::string dir, std::string stem);
  // A frame of `sys` listed at `time` (the caller's clock; the DEM's when omitted).
  void write_frame(const DemSystem& sys);
  void write_frame(const DemSystem& sys, double time);
  // The last frame listed again at a later `time`: a bed at rest looks the same.
  void repeat_frame(double time);
  // The walls of `sys` as surfaces; a plane as a square of half-width `extent`,
  // an infinite cylinder between z_lo and z_hi.
  void write_walls(const DemSystem& sys, double extent, double z_lo, double z_hi) const;
  std::size_t frames() const { return files_; }  // .vtp files written
  const std::vector<double>& times() const { return times_; }    // of the series' entries
  const std::vector<double>& entry_files() const { return file_of_; }  // the frame each entry shows
  // Continues a series whose entries (times, and the frame each shows) are already written.
  void resume(std::vector<double> times, std::vector<double> files);

 private:
  void write_pvd() const;
  std::string dir_, stem_;
  std::vector<double> times_, file_of_;
  std::size_t files_ = 0;
};

}  // namespace formats
