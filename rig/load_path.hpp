// A load path of the rig (the tube wall, or the base plate): the vertical DEM
// force on its wall, averaged per sample period (the "truth" the paper plotted),
// drives the path's mount. The mount reading, averaged per sub-period of the
// oversampled acquisition clock, goes through the acquisition module's
// anti-aliasing filter as the record grows: only the filter's reach of the
// oversampled signal is kept, the rest is stored at the sample rate (in
// memory, or on a file for a long record). The sample
// clock is independent of the DEM step: a step that straddles a boundary is split.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "common/state_archive.hpp"
#include "rig/mount.hpp"
#include "rig/sample_store.hpp"
#include "sensors/strain_gauge.hpp"

namespace rig {

// The DEM walls the rig builds (rig_walls), and what a load path carries by
// the wall it reads: the tube's, the base plate's, or another wall of a scene.
inline constexpr const char* kTubeWall = "tube";
inline constexpr const char* kBaseWall = "base";
enum class PathRole { Tube, Base, Other };

struct LoadPathSpec {
  std::string name;        // names its channels and files, e.g. "wall", "base"
  std::string wall;        // the DEM wall whose tally feeds it
  double sign = 1.0;       // +1: load = F_z on the wall (wall: positive up); -1: load = -F_z (base: positive down)
  MountSpec mount;
  PathRole role() const { return wall == kTubeWall ? PathRole::Tube : wall == kBaseWall ? PathRole::Base : PathRole::Other; }
};

class LoadPathRecorder {
 public:
  LoadPathRecorder(LoadPathSpec spec, double sample_rate_hz, const sensors::FilterSpec& filter);
  // Not copyable: a copy would append to the same record.
  LoadPathRecorder(const LoadPathRecorder&) = delete;
  LoadPathRecorder& operator=(const LoadPathRecorder&) = delete;
  LoadPathRecorder(LoadPathRecorder&&) = default;
  LoadPathRecorder& operator=(LoadPathRecorder&&) = default;
  // One DEM step of length dt during which the wall's F_z was `force_z`.
  void add_dem_step(double force_z, double dt);
  // A quiet interval with a constant force (the mount still rings down).
  void add_constant(double force_z, double duration);
  // The run has ended: a last sub-period short of complete by no more than
  // `max_gap` (the DEM's last step: a run of whole steps stops up to one step
  // short of its duration) or a thousandth of itself is completed with the
  // last load, so a record that runs to its end keeps its last sample.
  void end_record(double max_gap);
  // Room for a record of `samples` sample periods (the planned length), so a
  // long record does not grow by doubling.
  void reserve(std::size_t samples);

  const LoadPathSpec& spec() const { return spec_; }
  double sample_rate() const { return rate_; }
  // The record, per completed sample period: the mean load (N), the mean
  // mount reading (N), and the mount reading through the anti-aliasing stage
  // (N; what the converter of a gauge carrying the whole load sees, before
  // offset and noise): columns kTruth, kMount, kFiltered of record().
  static constexpr int kTruth = 0, kMount = 1, kFiltered = 2, kColumns = 3;
  std::size_t samples() const { return record_->rows(); }
  std::shared_ptr<const SampleStore> record() const { return record_; }
  // Keeps the record in a file from now on (see SampleStore::use_file).
  void record_to(const std::string& path, bool resume) { record_->use_file(path, resume); }
  // One column of the whole record, copied (for checks on short records).
  std::vector<double> column(int c) const;
  std::vector<double> truth() const { return column(kTruth); }
  std::vector<double> mount_mean() const { return column(kMount); }
  std::vector<double> mount_filtered() const { return column(kFiltered); }
  const sensors::AntiAliasing& anti_aliasing() const { return aa_; }
  double elapsed() const { return time_; }
  // Everything recorded so far and the partial sample period (for a restart).
  void save(common::StateArchive& a, const std::string& prefix) const;
  void load(const common::StateArchive& a, const std::string& prefix);

 private:
  void accumulate(double load, double mount_mean, double dt);
  void complete_sub_period(double mount_mean);
  LoadPathSpec spec_;
  double rate_;
  int oversampling_;
  sensors::AntiAliasing aa_;
  MountModel mount_;
  double time_ = 0.0;
  double sub_period_, sub_filled_ = 0.0, sub_sum_ = 0.0;  // current sub-period
  double last_force_z_ = 0.0;                            // of the latest add_dem_step
  double truth_sum_ = 0.0, mount_sum_ = 0.0;              // current sample period
  int subs_in_sample_ = 0;
  std::shared_ptr<SampleStore> record_ = std::make_shared<SampleStore>(kColumns);
  // The oversampled mount readings the filter still reaches: history_[k] is
  // sub-period history_base_ + k; before the record it reads the first one.
  std::vector<double> history_;
  double first_sub_ = 0.0;
  long history_base_ = 0;
};

}  // namespace rig
