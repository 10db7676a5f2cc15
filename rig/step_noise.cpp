#include "rig/step_noise.hpp"

#include <cmath>
#include <vector>

#include "common/units.hpp"
#include "sensors/strain_gauge.hpp"

namespace rig {

double step_noise_sd(const AcquisitionSpec& spec, const PathSensors& ps, int steps, double step_time, double averaging, int records) {
  const double rate = spec.sample_rate, record = spec.pre_record + steps * step_time;
  const std::size_t n_os = static_cast<std::size_t>(record * rate * spec.filter.oversampling);
  const std::vector<double> zero(n_os, 0.0);
  const sensors::GaugeSpec gs = gauge_spec(ps);  // every gauge of the path alike
  std::vector<double> means;
  for (int rr = 0; rr < records; ++rr) {
    std::vector<double> path;
    for (int g = 0; g < ps.gauges; ++g) {
      common::Xoshiro256 rng = common::Xoshiro256::stream(spec.seed + 1000003, static_cast<std::uint64_t>(rr), g);
      const sensors::GaugeRecord r = sensors::acquire_gauge(gs, spec.filter, rate, zero, rng, spec.tare);
      if (path.empty()) path.assign(r.value.size(), 0.0);
      for (std::size_t i = 0; i < path.size(); ++i) path[i] += r.value[i];
    }
    for (int k = 0; k < steps; ++k) {
      const std::size_t b = static_cast<std::size_t>((spec.pre_record + (k + 1) * step_time) * rate);
      const std::size_t a = b - static_cast<std::size_t>(averaging * rate);
      double m = 0.0;
      for (std::size_t i = a; i < b && i < path.size(); ++i) m += path[i];
      means.push_back(m / static_cast<double>(b - a));
    }
  }
  double mu = 0.0, var = 0.0;
  for (double m : means) mu += m;
  mu /= means.size();
  for (double m : means) var += (m - mu) * (m - mu);
  return means.size() > 1 ? std::sqrt(var / (means.size() - 1)) : 0.0;
}


}  // namespace rig
