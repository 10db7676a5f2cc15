// One filling step's pour: the step's grains leave the hopper at its flux, at
// random (Poisson: a hopper's discharge fluctuates) or evenly spaced times,
// and enter the tube at random points of the hopper's release region, within
// one diameter below the release height and overlapping no grain.
#pragma once
#include <cstdint>

#include "common/random.hpp"
#include "protocols/experiment.hpp"
#include "protocols/hopper.hpp"
#include "sim/dem_system.hpp"

namespace protocols {

// The top of the highest grain (0 for an empty tube): how far the bed
// reaches, for the fall time and the deep bed's floor (the fill height is
// rig::bed_surface_height).
double highest_grain_top(const sim::ParticleArrays& p);

// Where a pour stands; trivially copyable, so a mid-step checkpoint keeps it
// as it is.
struct PourState {
  double next_arrival = 0.0;  // s, DEM time of the next grain
  double poured_mass = 0.0;   // kg added so far
  std::int32_t poured = 0;    // grains added so far
  double last_added = 0.0;    // s, DEM time of the latest grain
  double fall_time = 0.0;     // s, from the release to the bed's top at the step's start
};

class StepPour {
 public:
  // The pour of step `step` (0-based) of grains centred at `z_release`; draws
  // the first arrival from `rng`.
  StepPour(const Experiment& e, const HopperStream& hopper, int step, double z_release, const sim::DemSystem& sys,
           common::Xoshiro256& rng);
  // Adds the grains whose time has come, as many as find room this DEM step.
  void add_due_grains(sim::DemSystem& sys, common::Xoshiro256& rng);
  bool all_added() const { return state.poured >= grains_; }
  // Every grain added, none in flight, and the last one has had the time to
  // fall to the bed: the pour is over.
  bool fallen(const sim::DemSystem& sys) const;
  double release_height() const { return z_release_; }

  PourState state;

 private:
  double interval(common::Xoshiro256& rng) const;

  const Experiment& e_;
  const HopperStream& hopper_;
  double z_release_, rate_;
  int grains_, material_;
};

}  // namespace protocols
