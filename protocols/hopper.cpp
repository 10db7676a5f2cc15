#include "protocols/hopper.hpp"

#include <algorithm>
#include <cmath>

namespace protocols {

const common::Section<HopperSpec>& hopper_fields() {
  static const auto table = [] {
    using K = HopperSpec::Kind;
    common::Section<HopperSpec> t("hopper", "Where the grains come from: the lab's conical hopper or a point source.");
    t.choice("kind", &HopperSpec::kind, std::vector<std::pair<std::string, K>>{{"point", K::Point}, {"conical", K::Conical}},
             "conical: the lab's hopper (Beverloo flux, spreading stream); point: grains at rest on a disc");
    t.number("outlet_diameter", &HopperSpec::outlet_diameter, common::positive("m"), "the outlet (inside the tube)");
    t.number("beverloo_c", &HopperSpec::beverloo_c, common::positive(""), "Beverloo's C (typically 0.55-0.65)");
    t.number("beverloo_k", &HopperSpec::beverloo_k, common::non_negative(""), "Beverloo's k: the empty annulus, in grain diameters");
    t.number("bulk_density", &HopperSpec::bulk_density, common::positive("kg/m^3"), "of the grains in the hopper");
    t.number("spread_angle", &HopperSpec::spread_angle, common::Range{0.0, 45.0, false, false, "deg from the vertical"},
             "half-angle of the stream's directions at the outlet (conical)");
    t.number("release_radius", &HopperSpec::release_radius, common::non_negative("m"), "the disc grains enter through; 0: the outlet's (point)");
    t.number("exit_velocity", &HopperSpec::exit_velocity, common::non_negative("m/s"), "downwards at release (point)");
    t.choice("arrivals", &HopperSpec::poisson_arrivals, std::vector<std::pair<std::string, bool>>{{"poisson", true}, {"regular", false}},
             "poisson: grains leave at random times, the discharge fluctuates");
    return t;
  }();
  return table;
}

double beverloo_flux(const HopperSpec& h, double d, double g) {
  const double opening = h.outlet_diameter - h.beverloo_k * d;
  return opening > 0 ? h.beverloo_c * h.bulk_density * std::sqrt(g) * std::pow(opening, 2.5) : 0.0;
}

HopperStream::HopperStream(const HopperSpec& h, double d, double flux, double radial_velocity)
    : kind_(h.kind), radial_velocity_(radial_velocity) {
  if (h.kind == HopperSpec::Kind::Point) {
    release_radius_ = h.release_radius > 0 ? h.release_radius : 0.5 * h.outlet_diameter;
    exit_speed_ = h.exit_velocity;
  } else {
    const double opening = std::max(0.0, h.outlet_diameter - h.beverloo_k * d);
    release_radius_ = 0.5 * opening;
    exit_speed_ = opening > 0 ? flux / (h.bulk_density * 0.25 * M_PI * opening * opening) : 0.0;
    cos_spread_ = std::cos(h.spread_angle * M_PI / 180.0);
  }
}

common::Vec3 HopperStream::draw_position(common::Xoshiro256& rng) const {
  const double rho = release_radius_ * std::sqrt(rng.uniform()), phi = 2 * M_PI * rng.uniform();
  return {rho * std::cos(phi), rho * std::sin(phi), 0.0};
}

common::Vec3 HopperStream::draw_velocity(common::Xoshiro256& rng) const {
  const double a = 2 * M_PI * rng.uniform();
  common::Vec3 v{radial_velocity_ * std::cos(a), radial_velocity_ * std::sin(a), -exit_speed_};
  if (kind_ == HopperSpec::Kind::Conical) {
    // A direction uniform in solid angle within the spread cone.
    const double c = 1.0 - (1.0 - cos_spread_) * rng.uniform(), s = std::sqrt(std::max(0.0, 1.0 - c * c));
    const double b = 2 * M_PI * rng.uniform();
    v += common::Vec3{exit_speed_ * s * std::cos(b), exit_speed_ * s * std::sin(b), exit_speed_ * (1.0 - c)};
  }
  return v;
}

}  // namespace protocols
