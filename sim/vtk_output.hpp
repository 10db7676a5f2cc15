// Particle snapshots for ParaView: VTK XML PolyData (.vtp) per frame with
// radius, velocity, contact-force magnitude and sleeping state as point data,
// a .pvd time series that lists them, and the walls as surface geometry.
#pragma once
#include <string>
#include <vector>

#include "sim/dem_system.hpp"

namespace sim {

class VtkSeries {
 public:
  // Frames go to dir/<stem>_<k>.vtp, the series to dir/<stem>.pvd, walls to dir/walls.vtp.
  VtkSeries(std::string dir, std::string stem);
  void write_frame(const DemSystem& sys);
  // The walls of `sys` as surfaces; a plane as a square of half-width `extent`,
  // an infinite cylinder between z_lo and z_hi.
  void write_walls(const DemSystem& sys, double extent, double z_lo, double z_hi) const;
  std::size_t frames() const { return times_.size(); }
  const std::vector<double>& times() const { return times_; }
  // Continues a series whose first frames (at these times) are already written.
  void resume(std::vector<double> times) { times_ = std::move(times); write_pvd(); }

 private:
  void write_pvd() const;
  std::string dir_, stem_;
  std::vector<double> times_;
};

}  // namespace sim
