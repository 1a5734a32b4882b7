#include "core/random.hpp"

#include <cmath>
#include <numbers>

namespace cranebench {
namespace {

struct Polar {
  double radius, angle;
};

Polar BoxMuller(std::mt19937_64& rng) {
  const double u1 = UniformUnit(rng);
  const double u2 = UniformUnit(rng);
  return {std::sqrt(-2.0 * std::log(1.0 - u1)), 2.0 * std::numbers::pi * u2};
}

}  // namespace

double DrawUniform(std::mt19937_64& rng, double low, double high) {
  return low + (high - low) * UniformUnit(rng);
}

double DrawLogUniform(std::mt19937_64& rng, double low, double high) {
  const double a = std::log(low), b = std::log(high);
  return std::exp(a + (b - a) * UniformUnit(rng));
}

double DrawNormal(std::mt19937_64& rng, double mean, double std_dev) {
  const Polar p = BoxMuller(rng);
  return mean + std_dev * p.radius * std::cos(p.angle);
}

std::mt19937_64 StreamGenerator(std::uint64_t seed, std::uint64_t stream, std::uint32_t substream) {
  std::seed_seq sequence{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32),
                         static_cast<std::uint32_t>(stream),
                         static_cast<std::uint32_t>(stream >> 32), substream};
  return std::mt19937_64(sequence);
}

double GaussianNoise::Next() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  const Polar p = BoxMuller(engine_);
  spare_ = p.radius * std::sin(p.angle);
  has_spare_ = true;
  return p.radius * std::cos(p.angle);
}

}  // namespace cranebench
