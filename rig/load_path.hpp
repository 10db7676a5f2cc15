// A load path of the rig (the tube wall, or the base plate): the vertical DEM
// force on its wall, averaged per sample period (the "truth" the paper plotted),
// drives the path's mount; the mount reading is averaged per sub-period of the
// oversampled acquisition clock, ready for the sensor chain. The sample clock is
// independent of the DEM step: a step that straddles a boundary is split.
#pragma once
#include <string>
#include <vector>

#include "rig/mount.hpp"
#include "sim/state_archive.hpp"

namespace rig {

struct LoadPathSpec {
  std::string name;        // e.g. "wall", "base"
  std::string wall;        // the DEM wall whose tally feeds it
  double sign = 1.0;       // +1: load = F_z on the wall (wall: positive up); -1: load = -F_z (base: positive down)
  MountSpec mount;
};

class LoadPathRecorder {
 public:
  LoadPathRecorder(LoadPathSpec spec, double sample_rate_hz, int oversampling);
  // One DEM step of length dt during which the wall's F_z was `force_z`.
  void add_step(double force_z, double dt);
  // A quiet interval with a constant force (the mount still rings down).
  void add_constant(double force_z, double duration);

  const LoadPathSpec& spec() const { return spec_; }
  double sample_rate() const { return rate_; }
  // Completed sample periods: mean load (N), and the mount reading per sub-period.
  const std::vector<double>& truth() const { return truth_; }
  const std::vector<double>& mount_oversampled() const { return mount_os_; }
  double elapsed() const { return time_; }
  // Everything recorded so far and the partial sample period (for a restart).
  void save(sim::StateArchive& a, const std::string& prefix) const;
  void load(const sim::StateArchive& a, const std::string& prefix);

 private:
  void accumulate(double load, double mount_mean, double dt);
  LoadPathSpec spec_;
  double rate_;
  int oversampling_;
  MountModel mount_;
  double time_ = 0.0;
  double sub_period_, sub_filled_ = 0.0, sub_sum_ = 0.0;  // current sub-period
  double truth_sum_ = 0.0;
  int subs_in_sample_ = 0;
  std::vector<double> truth_, mount_os_;
};

}  // namespace rig
