#include "sensors/strain_gauge.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "sensors/signal.hpp"

namespace sensors {

double AdcSpec::lsb() const { return 2.0 * range / std::ldexp(1.0, bits); }

std::vector<double> anti_aliasing_taps(const FilterSpec& f, double rate) {
  return kaiser_lowpass(rate * f.oversampling, f.passband * rate, f.stopband * rate, f.attenuation_db);
}

AntiAliasing anti_aliasing(const FilterSpec& f, double rate) {
  if (f.oversampling < 1) throw std::invalid_argument("oversampling must be >= 1");
  AntiAliasing aa;
  aa.taps = anti_aliasing_taps(f, rate);
  aa.oversampling = f.oversampling;
  const double fs_os = rate * f.oversampling;
  const double fir_delay = 0.5 * (static_cast<double>(aa.taps.size()) - 1.0);  // oversampled samples
  aa.delay = std::max(0L, std::lround((f.delay_samples / rate + f.delay_seconds) * fs_os - fir_delay));
  aa.dc_gain = 0.0;
  for (double h : aa.taps) aa.dc_gain += h;
  return aa;
}

std::vector<double> anti_alias(const AntiAliasing& aa, const std::vector<double>& x) {
  const std::size_t n_out = x.size() / aa.oversampling;
  std::vector<double> y(n_out);
  const long taps = static_cast<long>(aa.taps.size());
  for (std::size_t m = 0; m < n_out; ++m) {
    const long newest = static_cast<long>(m) * aa.oversampling - aa.delay;
    double acc = 0.0;
    for (long k = 0; k < taps; ++k) {
      const long idx = newest - k;
      acc += aa.taps[k] * x[idx < 0 ? 0 : idx];
    }
    y[m] = acc;
  }
  return y;
}

GaugeRecord acquire_gauge(const GaugeSpec& g, const FilterSpec& f, double rate, const std::vector<double>& load,
                          Xoshiro256& rng, double tare_seconds, std::size_t planned_samples) {
  const AntiAliasing aa = anti_aliasing(f, rate);
  return acquire_filtered_gauge(g, rate, anti_alias(aa, load), aa.dc_gain, rng, tare_seconds, planned_samples);
}

GaugeRecord acquire_filtered_gauge(const GaugeSpec& g, double rate, const std::vector<double>& filtered_load,
                                   double dc_gain, Xoshiro256& rng, double tare_seconds,
                                   std::size_t planned_samples) {
  const double vpn = g.bridge.volts_per_newton();
  // The bridge's imbalance passes the filter as a constant.
  const double offset = g.noise.offset_sigma * rng.normal();
  const std::size_t n = filtered_load.size();
  std::vector<double> out(n);
  for (std::size_t i = 0; i < n; ++i) out[i] = (filtered_load[i] + offset * dc_gain) * vpn;

  // Noise at the output rate (the converter's own noise sits after its filter).
  const double s2 = g.noise.sigma * g.noise.sigma;
  const double shares = g.noise.white_share + g.noise.pink_share + g.noise.hum_share;
  if (n > 0 && s2 > 0.0 && shares > 0.0) {
    const double w = std::sqrt(s2 * g.noise.white_share / shares), p = std::sqrt(s2 * g.noise.pink_share / shares),
                 h = std::sqrt(s2 * g.noise.hum_share / shares);
    const std::size_t planned = std::max(n, planned_samples);
    std::vector<double> pink = coloured_noise(rng, planned, rate, 1.0, rate / static_cast<double>(planned), p);
    double norm = 0.0;
    for (int k = 1; k <= g.noise.harmonics; ++k) norm += 0.5 / (k * k);
    const double hum_scale = g.noise.harmonics > 0 ? h / std::sqrt(norm) : 0.0;
    std::vector<double> phase(g.noise.harmonics);
    for (double& ph : phase) ph = 2.0 * M_PI * rng.uniform();
    for (std::size_t i = 0; i < n; ++i) {
      const double t = i / rate;
      double hum = 0.0;
      for (int k = 1; k <= g.noise.harmonics; ++k)
        if (k * g.noise.mains_hz < 0.5 * rate) hum += std::sin(2.0 * M_PI * k * g.noise.mains_hz * t + phase[k - 1]) / k;
      const double noise = w * rng.normal() + pink[i] + hum_scale * hum + g.noise.drift_per_second * t;
      out[i] += noise * vpn;
    }
  }

  // ADC: round to the nearest code, clip at the rails.
  GaugeRecord rec;
  rec.code.resize(n);
  rec.value.resize(n);
  const double lsb = g.adc.lsb();
  const double max_code = std::ldexp(1.0, g.adc.bits - 1) - 1.0, min_code = -std::ldexp(1.0, g.adc.bits - 1);
  for (std::size_t i = 0; i < n; ++i) {
    double c = std::nearbyint(out[i] / lsb);
    if (c >= max_code) { c = max_code; ++rec.clipped; }
    if (c <= min_code) { c = min_code; ++rec.clipped; }
    rec.code[i] = static_cast<std::int32_t>(c);
    rec.value[i] = c * lsb / vpn / kStandardGravity;  // calibrated: kg mass-force
  }
  const std::size_t nt = std::min(n, static_cast<std::size_t>(std::llround(tare_seconds * rate)));
  rec.tare = nt > 0 ? mean(rec.value, 0, nt) : 0.0;
  for (double& v : rec.value) v -= rec.tare;
  return rec;
}

}  // namespace sensors
