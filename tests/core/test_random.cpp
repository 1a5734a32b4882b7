// The one seeded random module (core/random.hpp): the standard engine and the portable mapping of
// its raw output to [0, 1), the distributions' moments and bounds, one reproducible stream per
// (seed, stream, substream), and the Box–Muller pairs of GaussianNoise with their statistics.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>

#include "core/random.hpp"

namespace cranebench {
namespace {

TEST(Random, TheEngineIsTheStandardOneAndUniformUsesItsTop53Bits) {
  // [rand.predef]: the 10000th output of a default-constructed mt19937_64.
  std::mt19937_64 reference;
  reference.discard(9999);
  EXPECT_EQ(reference(), 9981545732273789042ull);

  std::mt19937_64 a, b;
  for (int i = 0; i < 100; ++i) {
    const std::uint64_t raw = a();
    EXPECT_EQ(UniformUnit(b), static_cast<double>(raw >> 11) / 9007199254740992.0);
  }
}

TEST(Random, UniformFromRawMapsTheTop53BitsIntoTheUnitInterval) {
  // [rand.predef]: the 10000th output of a default-constructed mt19937_64 is 9981545732273789042.
  std::mt19937_64 engine;
  engine.discard(9999);
  const std::uint64_t raw = engine();
  ASSERT_EQ(raw, 9981545732273789042ull);
  EXPECT_EQ(UniformFromRaw(raw), static_cast<double>(raw >> 11) / 9007199254740992.0);
  EXPECT_EQ(UniformFromRaw(0), 0.0);
  EXPECT_LT(UniformFromRaw(~std::uint64_t{0}), 1.0);
}

TEST(Random, DistributionsHaveTheirMomentsAndBounds) {
  std::mt19937_64 rng = StreamGenerator(1, 0, 0);
  constexpr int kN = 20000;
  double sum = 0, sum2 = 0, log_sum = 0;
  for (int i = 0; i < kN; ++i) {
    const double x = DrawNormal(rng, 2.0, 0.5);
    sum += x;
    sum2 += x * x;
    const double u = DrawUniform(rng, -1.0, 3.0);
    EXPECT_GE(u, -1.0);
    EXPECT_LT(u, 3.0);
    const double l = DrawLogUniform(rng, 0.2, 0.5);
    EXPECT_GE(l, 0.2);
    EXPECT_LE(l, 0.5);
    log_sum += std::log(l);
  }
  const double mean = sum / kN, var = sum2 / kN - mean * mean;
  // 5 standard errors: σ/√n = 0.0035 for the mean, ≈ σ²·√(2/n) = 0.0025 for the variance.
  EXPECT_NEAR(mean, 2.0, 5 * 0.5 / std::sqrt(kN));
  EXPECT_NEAR(var, 0.25, 5 * 0.25 * std::sqrt(2.0 / kN));
  // ln of a log-uniform draw is uniform on [ln 0.2, ln 0.5]: mean (ln 0.2 + ln 0.5)/2, sd 0.26.
  EXPECT_NEAR(log_sum / kN, 0.5 * (std::log(0.2) + std::log(0.5)), 5 * 0.265 / std::sqrt(kN));
}

TEST(Random, EachPointAndAxisHasItsOwnReproducibleStream) {
  std::mt19937_64 a = StreamGenerator(7, 3, 1), b = StreamGenerator(7, 3, 1);
  EXPECT_EQ(a(), b());
  EXPECT_NE(StreamGenerator(7, 3, 1)(), StreamGenerator(7, 4, 1)());
  EXPECT_NE(StreamGenerator(7, 3, 1)(), StreamGenerator(7, 3, 0)());
  EXPECT_NE(StreamGenerator(7, 3, 1)(), StreamGenerator(8, 3, 1)());
  // The upper 32 bits of the seed matter too.
  EXPECT_NE(StreamGenerator(1, 0, 0)(), StreamGenerator(1 + (1ull << 32), 0, 0)());
}

TEST(Random, GaussianNoiseIsBoxMullerInPairsOnTheSeededEngine) {
  // z₁ = r cos φ, then z₂ = r sin φ of the same two uniforms (r = √(−2 ln(1 − u₁)), φ = 2π u₂),
  // from std::mt19937_64(seed); then the next two outputs.
  std::mt19937_64 engine(42);
  GaussianNoise noise(42);
  for (int pair = 0; pair < 1000; ++pair) {
    const double u1 = UniformFromRaw(engine()), u2 = UniformFromRaw(engine());
    const double r = std::sqrt(-2.0 * std::log(1.0 - u1)), phi = 2.0 * std::numbers::pi * u2;
    EXPECT_EQ(noise.Next(), r * std::cos(phi)) << pair;
    EXPECT_EQ(noise.Next(), r * std::sin(phi)) << pair;
  }
  // The same seed gives the same sequence, another seed another one.
  GaussianNoise a(7), b(7), c(8);
  int differing = 0;
  for (int k = 0; k < 100; ++k) {
    const double x = a.Next();
    EXPECT_EQ(x, b.Next()) << k;
    differing += x != c.Next() ? 1 : 0;
  }
  EXPECT_EQ(differing, 100);
}

TEST(Random, GaussianNoiseHasTheStatisticsOfAStandardNormal) {
  // n = 400000 deviates: standard errors 1/√n = 0.0016 for the mean, √(2/n) = 0.0022 for the
  // variance, √(96/n) = 0.015 for the fourth moment (3), √(p(1 − p)/n) = 0.00033 for
  // P(|z| > 2) = 0.0455, and 1/√(n/2) = 0.0022 for the correlation of z₁ and z₂ within a pair
  // and of consecutive pairs' z₁. Tolerances: 5 standard errors.
  constexpr int kN = 400000;
  GaussianNoise noise(2024);
  double sum = 0, sum2 = 0, sum4 = 0, within = 0, across = 0, previous_first = 0;
  int beyond_two = 0;
  for (int k = 0; k < kN / 2; ++k) {
    const double z1 = noise.Next(), z2 = noise.Next();
    for (const double z : {z1, z2}) {
      sum += z;
      sum2 += z * z;
      sum4 += z * z * z * z;
      beyond_two += std::abs(z) > 2.0 ? 1 : 0;
    }
    within += z1 * z2;
    across += z1 * previous_first;
    previous_first = z1;
  }
  const double mean = sum / kN, var = sum2 / kN - mean * mean;
  EXPECT_NEAR(mean, 0.0, 5 / std::sqrt(kN));
  EXPECT_NEAR(var, 1.0, 5 * std::sqrt(2.0 / kN));
  EXPECT_NEAR(sum4 / kN, 3.0, 5 * std::sqrt(96.0 / kN));
  const double p_two = std::erfc(2.0 / std::numbers::sqrt2);  // 0.0455
  EXPECT_NEAR(static_cast<double>(beyond_two) / kN, p_two, 5 * std::sqrt(p_two * (1 - p_two) / kN));
  EXPECT_NEAR(within / (kN / 2), 0.0, 5 / std::sqrt(kN / 2.0));
  EXPECT_NEAR(across / (kN / 2), 0.0, 5 / std::sqrt(kN / 2.0));
}

}  // namespace
}  // namespace cranebench
