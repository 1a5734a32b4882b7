// The actuator module (sim/actuator.hpp): the force limit S, the slew-rate limit R and the
// whole-sample delay D_d, each alone, their order, and the module against the chain as
// RunClosedLoop wrote it inline before the module existed, bit for bit.
#include "sim/actuator.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

namespace cranebench {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

ControllerGains Gains(double force_limit_N, int delay_samples) {
  ControllerGains g;
  g.force_limit_N = force_limit_N;
  g.delay_samples = delay_samples;
  return g;
}

ActuatorSettings RateLimit(double rate_limit_N_per_s) {
  ActuatorSettings a;
  a.rate_limit_N_per_s = rate_limit_N_per_s;
  return a;
}

// The x axis of the applied force for a sequence of x commands (y commanded 0).
std::vector<double> AppliedX(const ControllerGains& gains, const ActuatorSettings& settings,
                             const std::vector<double>& commands) {
  Actuator actuator(gains, settings);
  std::vector<double> out;
  for (const double u : commands) out.push_back(actuator.Step(Vec2(u, 0.0)).applied[0]);
  return out;
}

TEST(Actuator, ForceLimitSaturatesEachAxis) {
  Actuator actuator(Gains(50.0, 0), ActuatorSettings{});
  const ActuatorOutput out = actuator.Step(Vec2(80.0, -20.0));
  EXPECT_EQ(out.saturated, Vec2(50.0, -20.0));
  EXPECT_EQ(out.applied, Vec2(50.0, -20.0));
  EXPECT_EQ(actuator.Step(Vec2(-1e12, 1e12)).applied, Vec2(-50.0, 50.0));
}

TEST(Actuator, NoLimitsPassTheCommandBitForBit) {
  Actuator actuator(Gains(kInf, 0), ActuatorSettings{});
  for (const double u : {0.1, -3e8, 1e-300, 12345.678}) {
    EXPECT_EQ(actuator.Step(Vec2(u, -u)).applied, Vec2(u, -u));
  }
}

TEST(Actuator, RateLimitRampsByRhoTsPerSample) {
  // ρ T_s = 2000 N/s · 1 ms = 2 N per sample: a 9 N step arrives in five samples.
  const ControllerGains g = Gains(kInf, 0);
  ASSERT_EQ(g.sample_period_s, 1e-3);
  const std::vector<double> applied =
      AppliedX(g, RateLimit(2000.0), {9.0, 9.0, 9.0, 9.0, 9.0, 9.0, -1.0});
  const std::vector<double> expected = {2.0, 4.0, 6.0, 8.0, 9.0, 9.0, 7.0};
  ASSERT_EQ(applied.size(), expected.size());
  for (std::size_t k = 0; k < expected.size(); ++k) {
    EXPECT_NEAR(applied[k], expected[k], 1e-12) << "sample " << k;  // ρT_s = 2 up to rounding
  }
}

TEST(Actuator, DelayHoldsZeroUntilTheFirstCommandArrives) {
  const std::vector<double> applied =
      AppliedX(Gains(kInf, 3), ActuatorSettings{}, {1.0, 2.0, 3.0, 4.0, 5.0, 6.0});
  EXPECT_EQ(applied, (std::vector<double>{0.0, 0.0, 0.0, 1.0, 2.0, 3.0}));
}

TEST(Actuator, SaturationComesBeforeTheRateLimitAndTheDelayLast) {
  // S then R: the limiter tracks ±5, so after the command flips it leaves 5 at once. R then S
  // would have wound up to 8 and still apply 5 for two samples after the flip.
  const ControllerGains g = Gains(5.0, 1);
  const std::vector<double> commands = {100.0, 100.0, 100.0, 100.0, -100.0, -100.0, -100.0};
  const std::vector<double> applied = AppliedX(g, RateLimit(2000.0), commands);
  const std::vector<double> expected = {0.0, 2.0, 4.0, 5.0, 5.0, 3.0, 1.0};  // one sample late
  ASSERT_EQ(applied.size(), expected.size());
  for (std::size_t k = 0; k < expected.size(); ++k) {
    EXPECT_NEAR(applied[k], expected[k], 1e-12) << "sample " << k;
  }
  Actuator actuator(g, RateLimit(2000.0));
  EXPECT_EQ(actuator.Step(Vec2(100.0, -7.0)).saturated, Vec2(5.0, -5.0));  // S, undelayed
}

// The actuator chain exactly as RunClosedLoop computed it inline (sim/closed_loop.cpp before
// sim/actuator existed), kept here as the reference the module must reproduce bit for bit.
struct InlineChain {
  InlineChain(const ControllerGains& g, const ActuatorSettings& a)
      : force_limit_N(g.force_limit_N),
        rate_limited(std::isfinite(a.rate_limit_N_per_s)),
        max_step_N(a.rate_limit_N_per_s * g.sample_period_s),
        delay_line(static_cast<std::size_t>(g.delay_samples) + 1, Vec2::Zero()) {}

  ActuatorOutput Step(long k, const Vec2& u_cmd) {
    const Vec2 limited = SaturateForce(u_cmd, force_limit_N);
    if (rate_limited) {
      rate_limited_force +=
          (limited - rate_limited_force).cwiseMax(-max_step_N).cwiseMin(max_step_N);
    } else {
      rate_limited_force = limited;
    }
    delay_line[static_cast<std::size_t>(k % static_cast<long>(delay_line.size()))] =
        rate_limited_force;
    return {limited,
            delay_line[static_cast<std::size_t>((k + 1) % static_cast<long>(delay_line.size()))]};
  }

  double force_limit_N;
  bool rate_limited;
  double max_step_N;
  Vec2 rate_limited_force = Vec2::Zero();
  std::vector<Vec2> delay_line;
};

bool SameBits(const Vec2& a, const Vec2& b) {
  return std::bit_cast<std::uint64_t>(a[0]) == std::bit_cast<std::uint64_t>(b[0]) &&
         std::bit_cast<std::uint64_t>(a[1]) == std::bit_cast<std::uint64_t>(b[1]);
}

TEST(Actuator, MatchesTheInlineChainBitForBit) {
  struct Case {
    double force_limit_N, rate_limit_N_per_s, sample_period_s;
    int delay_samples;
  };
  const Case cases[] = {{kInf, kInf, 1e-3, 0}, {50.0, kInf, 1e-3, 0},   {kInf, 2000.0, 1e-3, 0},
                        {kInf, kInf, 1e-3, 4}, {50.0, 1000.0, 1e-3, 2}, {7.5, 333.3, 2.5e-3, 7},
                        {1e9, 1e-3, 1e-2, 1}};
  std::mt19937_64 random(21);
  std::normal_distribution<double> command(0.0, 60.0);
  for (const Case& c : cases) {
    ControllerGains g = Gains(c.force_limit_N, c.delay_samples);
    g.sample_period_s = c.sample_period_s;
    const ActuatorSettings a = RateLimit(c.rate_limit_N_per_s);
    Actuator module(g, a);
    InlineChain reference(g, a);
    for (long k = 0; k < 5000; ++k) {
      Vec2 u(command(random), command(random));
      if (k % 997 == 0) u[0] = 1e12;  // far beyond every limit
      const ActuatorOutput expected = reference.Step(k, u);
      const ActuatorOutput got = module.Step(u);
      ASSERT_TRUE(SameBits(got.saturated, expected.saturated)) << "sample " << k;
      ASSERT_TRUE(SameBits(got.applied, expected.applied)) << "sample " << k;
    }
  }
}

}  // namespace
}  // namespace cranebench
