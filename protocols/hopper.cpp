#include "protocols/hopper.hpp"

#include <algorithm>
#include <cmath>

namespace protocols {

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
