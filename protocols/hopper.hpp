// The hopper above the tube and the stream of grains it pours: where a grain
// enters, how fast and in which direction, and the mass flux.
//
// Two kinds. `point`: grains appear at rest (or at a given exit velocity) at
// random points of a disc, as the paper's LIGGGHTS insertion does. `conical`:
// the lab's conical hopper. Its flux is Beverloo's, W = C rho_b sqrt(g)
// (D_o - k d)^(5/2) (Beverloo, Leniger and van de Velde, Chem. Eng. Sci. 15,
// 260, 1961), for an opening in a flat bottom; a steep cone discharges
// somewhat faster, which is not modelled, so the cone's angle enters
// nothing here (a given protocol.flux replaces Beverloo's). Grains
// leave through the effective opening D_o - k d (the empty annulus of k
// diameters at the rim), at the mean speed continuity gives, W / (rho_b pi
// (D_o - k d)^2 / 4), in directions spread over a cone of half-angle
// `spread_angle` about the vertical (uniform in solid angle), so the stream
// widens as it falls: the release region's size, which finding 12 of the
// paper varies, is the outlet's diameter and this spread.
#pragma once
#include "common/fields.hpp"
#include "common/random.hpp"
#include "common/units.hpp"
#include "common/vec3.hpp"

namespace protocols {

struct HopperSpec {
  enum class Kind { Point, Conical };
  Kind kind = Kind::Point;
  double outlet_diameter = 0.0127;  // m; Beverloo gives ~0.01 kg/s for 4 mm glass beads
  double beverloo_c = 0.58;         // Beverloo constant C (typical 0.55-0.65)
  double beverloo_k = 1.5;          // Beverloo constant k (empty annulus, in grain diameters)
  double bulk_density = 1500.0;     // kg/m^3 (packing 0.6 of 2500)
  double spread_angle = 2.0;        // deg, half-angle of the stream's directions at the outlet (conical)
  double release_radius = 0.0;      // m; 0 = the outlet radius (point)
  double exit_velocity = 0.0;       // m/s downwards at release (point)
  bool poisson_arrivals = true;     // grains leave at random (Poisson) times: the discharge fluctuates
};

// The experiment's `hopper:` section. A conical hopper's release region and
// exit speed follow from its outlet and flux (its release_radius and
// exit_velocity stay unset); a point source has no spread.
const common::Section<HopperSpec>& hopper_fields();

// Beverloo's law for a hopper's mass flux: W = C rho_b sqrt(g) (D_o - k d)^(5/2).
double beverloo_flux(const HopperSpec& h, double particle_diameter, double g = common::kGravity);

// The stream of one experiment's hopper, at its flux (kg/s; the Beverloo
// flux or a given one), with an optional random radial velocity added to
// every grain (the paper's 0.1 m/s case).
class HopperStream {
 public:
  HopperStream(const HopperSpec& h, double particle_diameter, double flux, double radial_velocity);
  double release_radius() const { return release_radius_; }  // m, the disc grains enter through
  double exit_speed() const { return exit_speed_; }          // m/s, along the stream
  double largest_speed() const { return exit_speed_ + radial_velocity_; }
  // A grain's entry point in the disc, (x, y) about the tube's axis.
  common::Vec3 draw_position(common::Xoshiro256& rng) const;
  common::Vec3 draw_velocity(common::Xoshiro256& rng) const;

 private:
  HopperSpec::Kind kind_;
  double release_radius_ = 0.0, exit_speed_ = 0.0, cos_spread_ = 1.0, radial_velocity_ = 0.0;
};

}  // namespace protocols
