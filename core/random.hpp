// The one seeded random module: every random number of cranebench (the sea's phases and
// frequencies, the sensor noise, a sweep's Monte-Carlo draws) comes from std::mt19937_64, whose
// output sequence the C++ standard fixes, through the functions below, which are written here from
// its raw 64-bit output instead of std::*_distribution (whose algorithms differ between standard
// libraries). So a seed gives the same numbers on every platform (log, exp, sin and cos come from
// the C library: last-bit differences between libms are possible).
//
//   uniform      u = (x >> 11) · 2⁻⁵³ ∈ [0, 1)              (the top 53 bits of one output)
//   log-uniform  exp(ln low + (ln high − ln low) · u)
//   normal       Box–Muller on two uniforms u₁, u₂:  r = √(−2 ln(1 − u₁)), φ = 2π u₂,
//                z₁ = r cos φ, z₂ = r sin φ (independent standard normals; 1 − u₁ ∈ (0, 1], so
//                the logarithm is finite)
#pragma once

#include <cstdint>
#include <random>

namespace cranebench {

// u ∈ [0, 1) from one raw output.
inline double UniformFromRaw(std::uint64_t raw) {
  return static_cast<double>(raw >> 11) * 0x1.0p-53;
}
inline double UniformUnit(std::mt19937_64& rng) {
  return UniformFromRaw(rng());
}
double DrawUniform(std::mt19937_64& rng, double low, double high);
double DrawLogUniform(std::mt19937_64& rng, double low, double high);  // 0 < low
// mean + std_dev · z₁ (one deviate from two uniforms).
double DrawNormal(std::mt19937_64& rng, double mean, double std_dev);

// A generator for one stream of a seeded family: std::mt19937_64 seeded with
// std::seed_seq{seed (low, high 32 bits), stream (low, high), substream}, both fully specified by
// the standard. A sweep uses stream = point, substream = axis.
std::mt19937_64 StreamGenerator(std::uint64_t seed, std::uint64_t stream, std::uint32_t substream);

// Standard normal deviates in pairs (z₁, then z₂ of the same two uniforms). Fixed size, no heap.
class GaussianNoise {
 public:
  explicit GaussianNoise(std::uint64_t seed) : engine_(seed) {}
  double Next();

 private:
  std::mt19937_64 engine_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace cranebench
