#include "sensors/strain_gauge.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "common/units.hpp"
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
  // The noise shaping: the folded power response P(f) = |H(f)|^2 + |H(fs - f)|^2
  // (the further images are below the stopband), as a linear-phase FIR at the
  // output rate by frequency sampling of sqrt(P) with a Hann window.
  constexpr int half = 64, grid = 1024;
  std::vector<double> amp(grid / 2 + 1);
  for (int k = 0; k <= grid / 2; ++k) {
    const double fk = rate * k / grid;
    const double a = fir_gain(aa.taps, fs_os, fk) / aa.dc_gain, b = fir_gain(aa.taps, fs_os, rate - fk) / aa.dc_gain;
    amp[k] = std::sqrt(a * a + b * b);
  }
  double power = 0.0;
  for (int n = -half; n <= half; ++n) {
    double g = amp[0];
    for (int k = 1; k < grid / 2; ++k) g += 2.0 * amp[k] * std::cos(2.0 * M_PI * k * n / grid);
    g += amp[grid / 2] * std::cos(M_PI * n);
    g *= 0.5 * (1.0 + std::cos(M_PI * n / (half + 1))) / grid;
    aa.noise_shaping.push_back(g);
    power += g * g;
  }
  for (double& g : aa.noise_shaping) g /= std::sqrt(power);
  return aa;
}

double AntiAliasing::noise_bandwidth(double rate) const {
  if (noise_shaping.empty()) return 0.5 * rate;
  double dc = 0.0;
  for (double g : noise_shaping) dc += g;
  return 0.5 * rate / (dc * dc);
}

std::vector<double> anti_alias(const AntiAliasing& aa, const std::vector<double>& x) {
  const std::size_t n_out = x.size() / aa.oversampling;
  std::vector<double> y(n_out);
  for (std::size_t m = 0; m < n_out; ++m) y[m] = aa.output(static_cast<long>(m), [&](long i) { return x[i]; });
  return y;
}

GaugeRecord acquire_gauge(const GaugeSpec& g, const FilterSpec& f, double rate, const std::vector<double>& load,
                          Xoshiro256& rng, double tare_seconds) {
  const AntiAliasing aa = anti_aliasing(f, rate);
  return acquire_filtered_gauge(g, rate, anti_alias(aa, load), aa, rng, tare_seconds);
}

std::vector<double> mains_phases(Xoshiro256 rng, int harmonics) {
  std::vector<double> ph(static_cast<std::size_t>(std::max(0, harmonics)));
  for (double& p : ph) p = 2.0 * M_PI * rng.uniform();
  return ph;
}

GaugeChain::GaugeChain(const GaugeSpec& g, double rate, const AntiAliasing& aa, Xoshiro256 rng)
    : g_(g), rate_(rate), vpn_(g.bridge.volts_per_newton()), lsb_(g.adc.lsb()),
      max_code_(std::ldexp(1.0, g.adc.bits - 1) - 1.0), min_code_(-std::ldexp(1.0, g.adc.bits - 1)), rng_(rng) {
  // The bridge's imbalance passes the filter as a constant.
  offset_load_ = g.noise.offset_sigma * rng_.normal() * aa.dc_gain;
  // Noise at the output rate (the converter's own noise sits after its filter).
  const double s2 = g.noise.sigma * g.noise.sigma;
  const double shares = g.noise.white_share + g.noise.pink_share + g.noise.hum_share;
  noisy_ = s2 > 0.0 && shares > 0.0;
  if (!noisy_) return;
  white_ = std::sqrt(s2 * g.noise.white_share / shares);
  const double p = std::sqrt(s2 * g.noise.pink_share / shares), h = std::sqrt(s2 * g.noise.hum_share / shares);
  double norm = 0.0;
  for (int k = 1; k <= g.noise.harmonics; ++k) norm += 0.5 / (k * k);
  hum_scale_ = g.noise.harmonics > 0 ? h / std::sqrt(norm) : 0.0;
  if (static_cast<int>(g.mains_phase.size()) >= g.noise.harmonics) {
    phase_.assign(g.mains_phase.begin(), g.mains_phase.begin() + std::max(0, g.noise.harmonics));
  } else {
    phase_.resize(std::max(0, g.noise.harmonics));
    for (double& ph : phase_) ph = 2.0 * M_PI * rng_.uniform();
  }
  pink_ = PinkNoise(rng_, rate, g.noise.pink_low_hz, p);
  // The shaping filter starts full of noise, as if the chain had run before the record.
  shaping_ = aa.noise_shaping;
  recent_.resize(shaping_.size());
  for (double& v : recent_) v = rng_.normal();
}

void GaugeChain::process(std::span<const double> load, std::span<std::int32_t> code, std::span<double> value) {
  for (std::size_t j = 0; j < load.size(); ++j, ++index_) {
    double volts = (load[j] + offset_load_) * vpn_;
    if (noisy_) {
      const double t = static_cast<double>(index_) / rate_;
      double hum = 0.0;
      for (int k = 1; k <= g_.noise.harmonics; ++k)
        if (k * g_.noise.mains_hz < 0.5 * rate_) hum += std::sin(2.0 * M_PI * k * g_.noise.mains_hz * t + phase_[k - 1]) / k;
      double white = 0.0;
      if (shaping_.empty()) {
        white = rng_.normal();
      } else {
        head_ = head_ + 1 == recent_.size() ? 0 : head_ + 1;
        recent_[head_] = rng_.normal();
        std::size_t at = head_;
        for (double tap : shaping_) {
          white += tap * recent_[at];
          at = at == 0 ? recent_.size() - 1 : at - 1;
        }
      }
      const double noise = white_ * white + pink_.next(rng_) + hum_scale_ * hum + g_.noise.drift_per_second * t;
      volts += noise * vpn_;
    }
    // ADC: round to the nearest code, clip at the rails.
    double c = std::nearbyint(volts / lsb_);
    if (c >= max_code_) { c = max_code_; ++clipped_; }
    if (c <= min_code_) { c = min_code_; ++clipped_; }
    code[j] = static_cast<std::int32_t>(c);
    value[j] = c * lsb_ / vpn_ / common::kGravity;  // calibrated: kg mass-force
  }
}

GaugeRecord acquire_filtered_gauge(const GaugeSpec& g, double rate, const std::vector<double>& filtered_load,
                                   const AntiAliasing& aa, Xoshiro256& rng, double tare_seconds) {
  const std::size_t n = filtered_load.size();
  GaugeChain chain(g, rate, aa, rng);
  GaugeRecord rec;
  rec.code.resize(n);
  rec.value.resize(n);
  chain.process(filtered_load, rec.code, rec.value);
  rec.clipped = chain.clipped();
  rng = chain.rng();
  const std::size_t nt = std::min(n, static_cast<std::size_t>(std::llround(tare_seconds * rate)));
  rec.tare = nt > 0 ? mean(rec.value, 0, nt) : 0.0;
  for (double& v : rec.value) v -= rec.tare;
  return rec;
}

}  // namespace sensors
