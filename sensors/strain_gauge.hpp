// One strain-gauge channel as the lab's chain sees a load: load -> strain of
// the mount -> Wheatstone bridge -> amplifier -> anti-aliasing filter (with the
// module's fixed input delay) -> ADC (clipping flagged) -> calibrated value,
// plus the noise, hum, offset and drift a real chain has, and taring at the
// start of the record. Knows loads and samples, not grains.
#pragma once
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "common/random.hpp"
#include "common/units.hpp"
#include "sensors/signal.hpp"

namespace sensors {

using common::Xoshiro256;

struct BridgeSpec {
  double strain_per_newton = 2.0e-5;  // calibration constant of the mount: 1000 microstrain at 50 N
  double bridge_factor = 0.5;         // output/(excitation GF strain): quarter 0.25, half 0.5, full 1.0
  double gauge_factor = 2.0;
  double excitation = 2.5;            // V (NI 9237 internal excitation)
  double gain = 1.0;                  // amplifier gain before the ADC
  double volts_per_newton() const { return excitation * bridge_factor * gauge_factor * strain_per_newton * gain; }
};

struct AdcSpec {
  int bits = 24;
  double range = 0.0625;  // V, symmetric full scale at the ADC input (NI 9237: +-25 mV/V at 2.5 V)
  double lsb() const;     // V per code
};

// NI 9237 class delta-sigma module: linear-phase filter, passband 0.45 fs,
// stopband 0.55 fs, >= 100 dB rejection, input delay 38.4/fs + 4.5 us.
struct FilterSpec {
  double passband = 0.45;        // fraction of the sample rate
  double stopband = 0.55;
  double attenuation_db = 100.0;
  int oversampling = 8;          // the chain runs at oversampling * fs before decimation
  double delay_samples = 38.4;   // module delay in output samples (plus delay_seconds)
  double delay_seconds = 4.5e-6;
};

// Noise of one gauge, in load units (N at the gauge) for easy calibration;
// it is added in volts at the ADC input.
struct NoiseSpec {
  double sigma = 0.0;          // N: std of the 2000 Hz reading (white + 1/f + hum), drift excluded
  double white_share = 0.80;   // shares of sigma^2
  double pink_share = 0.15;    // 1/f from pink_low_hz to fs/2
  // Below it the 1/f part is flat. A property of the gauge, not of the
  // record, so a step's noise does not depend on how many steps follow; it
  // lies below 1 / (the longest planned record) for the paper's protocols.
  double pink_low_hz = 1e-3;
  double hum_share = 0.05;     // mains lines
  double mains_hz = 50.0;
  int harmonics = 3;           // amplitudes 1, 1/2, 1/3 ... normalised to the hum share
  double drift_per_second = 0.0;  // N/s, slow zero drift (linear)
  double offset_sigma = 0.05;  // N, bridge imbalance at power-up (removed by taring)
};

struct GaugeSpec {
  std::string name;
  BridgeSpec bridge;
  AdcSpec adc;
  NoiseSpec noise;
  // The mains' phase per harmonic, rad: one source for every gauge of a rig
  // (each gauge picks it up with its own amplitude), so the two gauges of a
  // path add their hum instead of cancelling it at random. Empty: drawn from
  // the gauge's own stream (a gauge alone).
  std::vector<double> mains_phase;
};

// The phases of one mains source for `harmonics` harmonics, from its own stream.
std::vector<double> mains_phases(Xoshiro256 rng, int harmonics);

struct GaugeRecord {
  std::vector<double> value;         // kg mass-force, tared
  std::vector<std::int32_t> code;    // ADC codes
  std::size_t clipped = 0;           // samples at the ADC's limits
  double tare = 0.0;                 // kg subtracted by taring
};

// Acquires a gauge at `rate_hz` from its load sampled at oversampling*rate_hz
// (load[k] = mean load over that sub-period, N). The first `tare_seconds` of
// the record are averaged and subtracted, as the lab zeroes its channels.
// A record cut short, or acquired step by step, is the prefix of the
// complete one, sample for sample.
GaugeRecord acquire_gauge(const GaugeSpec& gauge, const FilterSpec& filter, double rate_hz,
                          const std::vector<double>& load, Xoshiro256& rng, double tare_seconds);

// The anti-aliasing filter of `filter` at the oversampled rate.
std::vector<double> anti_aliasing_taps(const FilterSpec& filter, double rate_hz);

// The module's input stage as a causal filter at the oversampled rate: output
// sample m is sum_k taps[k] x[m * oversampling - k - delay] (samples before the
// record count as the first one). `delay` is the module's input delay beyond
// the FIR's own, in oversampled samples.
struct AntiAliasing {
  std::vector<double> taps;
  long delay = 0;
  int oversampling = 1;
  double dc_gain = 1.0;  // sum of the taps
  // The converter's white noise enters before this filter, so at the output
  // rate its density follows the filter's power response folded at fs/2
  // (flat to the passband edge, -3 dB at fs/2). These taps at the output rate
  // give it that shape with unit power gain (sum of squares 1); empty: flat.
  std::vector<double> noise_shaping;
  // Bandwidth (Hz) over which the passband density of that noise integrates
  // to its variance: fs/2 for flat noise, a little less when shaped.
  double noise_bandwidth(double rate_hz) const;
  // Output sample m, reading the oversampled input as x(i) for i >= 0 (the
  // whole record at once and the streaming recorder both sum through here,
  // in the same order, so they agree bit for bit).
  template <class Input>
  double output(long m, const Input& x) const {
    const long newest = m * oversampling - delay;
    double acc = 0.0;
    for (std::size_t k = 0; k < taps.size(); ++k) {
      const long idx = newest - static_cast<long>(k);
      acc += taps[k] * x(idx < 0 ? 0 : idx);
    }
    return acc;
  }
};
AntiAliasing anti_aliasing(const FilterSpec& filter, double rate_hz);
// The filtered, delayed and decimated signal of an oversampled record.
std::vector<double> anti_alias(const AntiAliasing& aa, const std::vector<double>& oversampled);

// The chain after the anti-aliasing stage, sample by sample, so a record of
// any length streams through it in pieces: `filtered_load` is the gauge's
// load (N) through anti_aliasing(filter, rate_hz). Gives the ADC code and the
// calibrated value (kg mass-force) before taring. Pieces of a record are the
// prefix of the whole.
class GaugeChain {
 public:
  GaugeChain(const GaugeSpec& gauge, double rate_hz, const AntiAliasing& aa, Xoshiro256 rng);
  void process(std::span<const double> filtered_load, std::span<std::int32_t> code, std::span<double> value);
  std::size_t clipped() const { return clipped_; }
  std::size_t samples() const { return index_; }
  const Xoshiro256& rng() const { return rng_; }

 private:
  GaugeSpec g_;
  double rate_, vpn_, offset_load_ = 0.0, white_ = 0.0, hum_scale_ = 0.0, lsb_, max_code_, min_code_;
  bool noisy_ = false;
  Xoshiro256 rng_;
  PinkNoise pink_;
  std::vector<double> phase_;
  std::vector<double> shaping_, recent_;  // shaping taps; the last normals, newest at recent_[head_]
  std::size_t head_ = 0;
  std::size_t index_ = 0, clipped_ = 0;
};

// The rest of the chain after the anti-aliasing stage: `filtered_load` is the
// gauge's load (N) through anti_aliasing(filter, rate_hz), one value per
// output sample; a streaming acquisition computes it as the record grows
// (rig::LoadPathRecorder). Same result as acquire_gauge() on the oversampled
// load, up to the rounding of the filter's sum.
GaugeRecord acquire_filtered_gauge(const GaugeSpec& gauge, double rate_hz, const std::vector<double>& filtered_load,
                                   const AntiAliasing& aa, Xoshiro256& rng, double tare_seconds);

}  // namespace sensors
