// SinCos against the C library: 1e6 random angles over the range the model and the ship motion
// use (|x| < 1e4: swing angles, ship phases ω t over long runs), the quadrant edges, and the
// fall-back beyond 1e5.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <random>

#include "core/sincos.hpp"

namespace cranebench {
namespace {

// Distance in units of the last place of the C library's value (at least the ulp of 2^-52·|1|
// near a zero crossing, where only the absolute error means anything for an angle's sine).
double UlpError(double got, double want) {
  const double ulp = std::max(std::abs(std::nextafter(want, 2.0 * want + 1.0) - want),
                              std::numeric_limits<double>::epsilon() * 0.5);
  return std::abs(got - want) / ulp;
}

TEST(SinCos, WithinOneUlpOfTheCLibraryOverTheRangeUsed) {
  std::mt19937_64 rng(5);
  double worst = 0.0;
  for (const double range : {1.0, 10.0, 1e3, 1e4}) {
    std::uniform_real_distribution<double> u(-range, range);
    for (int i = 0; i < 250000; ++i) {
      const double x = u(rng);
      const SinCosPair p = SinCos(x);
      worst = std::max({worst, UlpError(p.sin, std::sin(x)), UlpError(p.cos, std::cos(x))});
    }
  }
  std::printf("SinCos vs libm: worst %.2f ulp over 1e6 angles\n", worst);
  // Faithful: the C library's (correctly rounded) value or its neighbour.
  EXPECT_LE(worst, 1.0);
}

TEST(SinCos, QuadrantEdgesSignsAndFallBack) {
  for (int k = -8; k <= 8; ++k) {
    for (const double eps : {-1e-9, 0.0, 1e-9}) {
      const double x = k * std::numbers::pi / 4 + eps;
      const SinCosPair p = SinCos(x);
      EXPECT_LE(std::abs(p.sin - std::sin(x)), 2.3e-16) << x;
      EXPECT_LE(std::abs(p.cos - std::cos(x)), 2.3e-16) << x;
    }
  }
  EXPECT_EQ(SinCos(0.0).sin, 0.0);
  EXPECT_EQ(SinCos(0.0).cos, 1.0);
  EXPECT_TRUE(std::signbit(SinCos(-0.0).sin));
  // Beyond the reduction's range, and non-finite: the C library's own values.
  for (const double x : {1e5, -3.7e7, 1e300}) {
    EXPECT_EQ(SinCos(x).sin, std::sin(x));
    EXPECT_EQ(SinCos(x).cos, std::cos(x));
  }
  EXPECT_TRUE(std::isnan(SinCos(std::numeric_limits<double>::infinity()).sin));
  EXPECT_TRUE(std::isnan(SinCos(std::nan("")).cos));
}

// The two-lane SSE2 form must be the scalar reference to the bit (each lane does the scalar
// operations in the same order): random angles of every range used, tiny ones, the edges.
TEST(SinCos, TwoLaneFormIsTheScalarFormBitForBit) {
  std::mt19937_64 rng(9);
  long differing = 0;
  auto same = [](const SinCosPair& a, const SinCosPair& b) {
    return std::bit_cast<std::uint64_t>(a.sin) == std::bit_cast<std::uint64_t>(b.sin) &&
           std::bit_cast<std::uint64_t>(a.cos) == std::bit_cast<std::uint64_t>(b.cos);
  };
  for (const double range : {1e-300, 1e-8, 0.05, 1.0, 10.0, 1e4, 2e5}) {
    std::uniform_real_distribution<double> u(-range, range);
    for (int i = 0; i < 200000; ++i) {
      const double x = u(rng);
      if (!same(SinCos(x), SinCosScalar(x))) ++differing;
    }
  }
  for (int k = -8; k <= 8; ++k) {
    const double x = k * std::numbers::pi / 4;
    for (const double y : {std::nextafter(x, -10.0), x, std::nextafter(x, 10.0)}) {
      if (!same(SinCos(y), SinCosScalar(y))) ++differing;
    }
  }
  for (const double x : {0.0, -0.0, 1e5, std::numeric_limits<double>::denorm_min()}) {
    if (!same(SinCos(x), SinCosScalar(x))) ++differing;
  }
  EXPECT_EQ(differing, 0);
}

}  // namespace
}  // namespace cranebench
