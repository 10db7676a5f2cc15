#include "sim/timestep.hpp"

#include <cmath>
#include <sstream>

#include "sim/contact_law.hpp"

namespace sim {

double rayleigh_time(const Material& m, double radius) {
  const double g = m.youngs_modulus / (2.0 * (1.0 + m.poisson_ratio));
  return M_PI * radius * std::sqrt(m.density / g) / (0.1631 * m.poisson_ratio + 0.8766);
}

double hertz_contact_time(double e, double r, double m, double v) {
  return 2.87 * std::pow(m * m / (r * e * e * v), 0.2);
}

double hertz_max_overlap(double e, double r, double m, double v) {
  return std::pow(15.0 * m * v * v / (16.0 * std::sqrt(r) * e), 0.4);
}

double hertz_max_force(double e, double r, double m, double v) {
  const double d = hertz_max_overlap(e, r, m, v);
  return hertz::kNormal * e * std::sqrt(r) * std::pow(d, 1.5);
}

TimestepBound timestep_bound(const MaterialTable& mt, const std::vector<GrainKind>& grains,
                             const std::vector<int>& wall_materials, double max_speed) {
  TimestepBound b;
  b.rayleigh = 1e300;
  b.hertz = 1e300;
  std::string hertz_pair, rayleigh_grain;
  const double v = std::max(max_speed, 1e-3);
  auto mass = [&](const GrainKind& g) {
    return mt.material(g.material).density * 4.0 / 3.0 * M_PI * g.radius * g.radius * g.radius;
  };
  for (std::size_t a = 0; a < grains.size(); ++a) {
    const GrainKind& ga = grains[a];
    const double tr = rayleigh_time(mt.material(ga.material), ga.radius);
    if (tr < b.rayleigh) {
      b.rayleigh = tr;
      std::ostringstream os;
      os << mt.material(ga.material).name << " grain of radius " << ga.radius << " m";
      rayleigh_grain = os.str();
    }
    for (std::size_t c = a; c < grains.size(); ++c) {
      const GrainKind& gc = grains[c];
      if (!mt.has_pair(ga.material, gc.material)) continue;
      const double ma = mass(ga), mc = mass(gc);
      const double th = hertz_contact_time(mt.pair(ga.material, gc.material).effective_youngs,
                                           ga.radius * gc.radius / (ga.radius + gc.radius), ma * mc / (ma + mc), v);
      if (th < b.hertz) {
        b.hertz = th;
        hertz_pair = mt.material(ga.material).name + "-" + mt.material(gc.material).name;
      }
    }
    for (int wm : wall_materials) {
      if (!mt.has_pair(ga.material, wm)) continue;
      const double th = hertz_contact_time(mt.pair(ga.material, wm).effective_youngs, ga.radius, mass(ga), v);
      if (th < b.hertz) {
        b.hertz = th;
        hertz_pair = mt.material(ga.material).name + "-" + mt.material(wm).name + " (wall)";
      }
    }
  }
  const double by_r = kRayleighFraction * b.rayleigh, by_h = kHertzFraction * b.hertz;
  std::ostringstream os;
  if (by_r <= by_h) os << "Rayleigh time of the " << rayleigh_grain;
  else os << "Hertz time of the " << hertz_pair << " pair at " << v << " m/s";
  b.limiting = os.str();
  b.stable = std::min(by_r, by_h);
  b.recommended = kRecommendedShare * b.stable;
  return b;
}

}  // namespace sim
