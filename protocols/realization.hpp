// One realization of a filling experiment, its parts assembled: the DEM with
// the rig's walls, the virtual acquisition, the hopper, the hanging tube, the
// snapshots, the random stream, and the totals kept from step to step. Saved
// and restored whole: a checkpoint is this, plus a StepCursor when it is taken
// inside a step.
#pragma once
#include <cstdint>
#include <optional>
#include <vector>

#include "formats/vtk_output.hpp"
#include "protocols/pour.hpp"
#include "protocols/quiet_detector.hpp"
#include "protocols/step_filling.hpp"
#include "rig/acquisition.hpp"
#include "rig/hanging_tube.hpp"

namespace protocols {

// Where a realization stands inside a filling step: everything the step keeps
// besides the parts below. Trivially copyable (kept in a checkpoint as it is).
struct StepCursor {
  std::int32_t step = -1;  // 0-based; -1: at a step boundary
  StepResult result;
  PourState pour;
  QuietState quiet;
  double seconds_before = 0.0;  // run time of this step before the checkpoint
  std::int64_t steps_t0 = 0;    // the realization's DEM steps when the step began
  common::Xoshiro256 rng{0};
};

// Where a checkpoint keeps the StepCursor.
inline constexpr const char* kStepCursorKey = "protocol/step_cursor";

class Realization {
 public:
  Realization(const Experiment& e, int index, int threads, const RealizationControl& control);
  // The state before step `next_step` (0-based).
  common::StateArchive save(int next_step) const;
  // The state inside step `cursor.step`.
  common::StateArchive save(const StepCursor& cursor) const;
  // Restores a saved state; returns the step to run next and sets `cursor`
  // when the state was saved inside that step (its step is -1 otherwise).
  int load(const common::StateArchive& a, StepCursor& cursor);
  // The acquisition's clock (its record starts pre_record before the DEM's).
  double clock(double dem_time) const { return e.sensors.pre_record + dem_time; }

  const Experiment& e;
  const int index, threads;
  const double step_time;  // s, pour and wait
  const double tube_top;   // m above the base
  sim::DemSystem sys;
  const int layers;  // the tube wall's height bins, one per grain diameter
  rig::Acquisition acq;
  const HopperStream hopper;
  std::optional<rig::HangingTube> hanging;
  std::optional<formats::VtkSeries> vtk;
  common::Xoshiro256 rng;
  int total = 0;               // grains poured so far
  double loaded_mass = 0.0;    // kg
  double next_snapshot = 0.0;  // s, DEM time of the next ParaView frame
  double next_frame = 0.0;     // s, DEM time of the next picture (control.on_frame); not kept in checkpoints
  RealizationResult out;
  std::vector<StepResult> results_so_far;  // completed steps with their window means
};

}  // namespace protocols
