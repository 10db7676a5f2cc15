// Reproducible randomness for every part (grain placement, the hopper, the
// sensor chain, scene fills): xoshiro256** (Blackman & Vigna) seeded through
// SplitMix64, with its own normal transform (Marsaglia's
// polar method), so the same seed gives the same noise with any standard
// library. Streams are derived from (seed, realization, channel).
#pragma once
#include <cmath>
#include <cstdint>

namespace common {

inline std::uint64_t splitmix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// SplitMix64 on its own: a small generator for scene fills, where one stream
// is enough.
struct SplitMix64 {
  std::uint64_t state;
  std::uint64_t next() { return splitmix64(state); }
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }  // [0, 1), 53 bits
};

class Xoshiro256 {
 public:
  explicit Xoshiro256(std::uint64_t seed) {
    std::uint64_t sm = seed;
    for (auto& w : s_) w = splitmix64(sm);
  }
  // Independent stream for one channel of one realization.
  static Xoshiro256 stream(std::uint64_t seed, std::uint64_t realization, std::uint64_t channel) {
    std::uint64_t sm = seed;
    std::uint64_t mixed = splitmix64(sm) ^ (realization * 0xd1b54a32d192ed03ULL);
    mixed = splitmix64(mixed) ^ (channel * 0x8cb92ba72f3d8dd7ULL);
    return Xoshiro256(splitmix64(mixed));
  }

  std::uint64_t next() {
    const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0]; s_[3] ^= s_[1]; s_[1] ^= s_[2]; s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }
  // Uniform in [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  // Standard normal, polar method (uses only sqrt and log).
  double normal() {
    if (has_spare_) { has_spare_ = false; return spare_; }
    double u, v, s;
    do {
      u = 2.0 * uniform() - 1.0;
      v = 2.0 * uniform() - 1.0;
      s = u * u + v * v;
    } while (s >= 1.0 || s == 0.0);
    const double f = std::sqrt(-2.0 * std::log(s) / s);
    spare_ = v * f;
    has_spare_ = true;
    return u * f;
  }

 private:
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::uint64_t s_[4];
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace common
