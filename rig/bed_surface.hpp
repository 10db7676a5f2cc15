// The fill height of a granular bed in the tube: where the packing fraction,
// averaged over the tube's cross-section in thin horizontal slabs, falls to
// half its bulk value. The highest grain lies about a diameter above that
// (a grain resting on the surface, or the crest of the top layer), which
// would bias h/d and the reference for pouring above the surface.
#pragma once
#include <vector>

#include "sim/particles.hpp"

namespace rig {

struct PackingProfile {
  double slab = 0.0;              // m, slab thickness
  std::vector<double> fraction;   // solid fraction of slab k, [k slab, (k + 1) slab)
};

// Each grain's exact volume in each slab (spherical segments), over the tube's
// cross-section pi R^2.
PackingProfile packing_profile(const sim::ParticleArrays& p, double tube_radius, double slab);

// The height (m) where the profile falls to half the bed's bulk fraction:
// the median of the slabs from one mean diameter above the base to two below
// the highest grain (a shallower bed: its densest slab). Interpolated
// linearly between slab centres; 0 for an empty tube.
double bed_surface_height(const sim::ParticleArrays& p, double tube_radius);

}  // namespace rig
