#include "rig/bed_surface.hpp"

#include <algorithm>
#include <cmath>

namespace rig {

PackingProfile packing_profile(const sim::ParticleArrays& p, double tube_radius, double slab) {
  PackingProfile prof;
  prof.slab = slab;
  double top = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) top = std::max(top, p.z[i] + p.radius[i]);
  prof.fraction.assign(static_cast<std::size_t>(std::ceil(top / slab)) + 1, 0.0);
  const double area = M_PI * tube_radius * tube_radius;
  // Volume of a sphere of radius r, centre zc, between heights a and b:
  // pi [r^2 u - u^3 / 3] over u = z - zc.
  auto part = [](double r, double u) { return M_PI * (r * r * u - u * u * u / 3.0); };
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double r = p.radius[i], zc = p.z[i];
    const long k0 = std::max(0L, static_cast<long>(std::floor((zc - r) / slab)));
    const long k1 = std::min(static_cast<long>(prof.fraction.size()) - 1, static_cast<long>(std::floor((zc + r) / slab)));
    for (long k = k0; k <= k1; ++k) {
      const double a = std::max(k * slab, zc - r) - zc, b = std::min((k + 1) * slab, zc + r) - zc;
      if (b > a) prof.fraction[static_cast<std::size_t>(k)] += (part(r, b) - part(r, a)) / (area * slab);
    }
  }
  return prof;
}

double bed_surface_height(const sim::ParticleArrays& p, double tube_radius) {
  if (p.size() == 0) return 0.0;
  double mean_d = 0.0, top = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    mean_d += 2.0 * p.radius[i] / static_cast<double>(p.size());
    top = std::max(top, p.z[i] + p.radius[i]);
  }
  const PackingProfile prof = packing_profile(p, tube_radius, 0.25 * mean_d);
  const std::vector<double>& f = prof.fraction;
  const double s = prof.slab;
  // The bulk: slabs clear of the base's first layer and of the surface.
  std::vector<double> bulk;
  for (std::size_t k = 0; k < f.size(); ++k) {
    const double zc = (k + 0.5) * s;
    if (zc > mean_d && zc < top - 2.0 * mean_d) bulk.push_back(f[k]);
  }
  double level;
  if (bulk.size() >= 4) {
    std::nth_element(bulk.begin(), bulk.begin() + bulk.size() / 2, bulk.end());
    level = bulk[bulk.size() / 2];
  } else {
    level = *std::max_element(f.begin(), f.end());
  }
  const double half = 0.5 * level;
  // From the top down, the first slab at or above half the bulk, and the
  // crossing between its centre and the next one up.
  for (std::size_t k = f.size(); k-- > 0;) {
    if (f[k] < half) continue;
    const double z0 = (k + 0.5) * s;
    if (k + 1 >= f.size()) return z0;
    const double f1 = f[k + 1];
    return z0 + s * (f[k] - half) / (f[k] - f1);
  }
  return 0.0;
}

}  // namespace rig
