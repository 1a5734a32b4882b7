// examples/laws/ngo_hong_smc.c, the Ngo–Hong SMC written again in C against cranebench/law.h,
// against the built-in law (NgoHongSmcStep, controllers/controller.hpp): the force and the four
// traced signals the same to the bit on random measurements, references, gains and nominal cranes,
// and along a closed-loop trajectory of c3-initial-swing. Where they differ the failure counts the
// samples and the largest difference in ulps.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <random>
#include <sstream>
#include <string>

#include "controllers/controller.hpp"
#include "crane_loop.hpp"
#include "law_library.hpp"

namespace cranebench::law_test {
namespace {

const cranebench_law* Twin() {
  static const cranebench_law* law = OpenLaw(CRANEBENCH_LAW_NGO_HONG_SMC_C);
  return law;
}

// The distance in ulps between two doubles of one sign (the total order of their bit patterns).
uint64_t UlpDistance(double a, double b) {
  auto ordered = [](double v) {
    const int64_t bits = std::bit_cast<int64_t>(v);
    return bits < 0 ? std::numeric_limits<int64_t>::min() - bits : bits;
  };
  const int64_t x = ordered(a), y = ordered(b);
  return x > y ? static_cast<uint64_t>(x) - static_cast<uint64_t>(y)
               : static_cast<uint64_t>(y) - static_cast<uint64_t>(x);
}

// The count of values compared and of values that differ in their bits, with the largest distance.
struct BitTally {
  long compared = 0, differing = 0;
  uint64_t max_ulps = 0;
  std::string first;

  void Compare(const char* what, long sample, double twin, double builtin) {
    ++compared;
    if (std::bit_cast<uint64_t>(twin) == std::bit_cast<uint64_t>(builtin)) return;
    ++differing;
    const uint64_t ulps = UlpDistance(twin, builtin);
    max_ulps = std::max(max_ulps, ulps);
    if (first.empty()) {
      std::ostringstream s;
      s.precision(17);
      s << what << " at sample " << sample << ": twin " << twin << ", built-in " << builtin << " ("
        << ulps << " ulps)";
      first = s.str();
    }
  }
};

// The twin's gains from the built-in law's: the same keys in the twin's field order.
std::vector<double> TwinGains(const ControllerGains& g) {
  const SlidingSurface& s = g.surface;
  return {s.lambda1[0], s.lambda1[1], s.lambda2[0], s.lambda2[1],        s.lambda3[0],
          s.lambda3[1], g.k_smc_N[0], g.k_smc_N[1], g.boundary_layer[0], g.boundary_layer[1]};
}

// One sample through both; every value of the force and the signals into the tally.
void CompareSample(const ControllerGains& gains, LawRun* twin, const Measurement& m,
                   const ReferenceSample& ref, long sample, BitTally* tally) {
  ControllerMemory memory = InitialMemory(gains);
  const ControlOutput builtin = NgoHongSmcStep(gains, &memory, m, ref, nullptr);
  ASSERT_EQ(twin->Step(ToMeasurement(m), ToReference(ref)), CRANEBENCH_OK) << twin->message();
  const cranebench_output& out = twin->output();
  const std::vector<double>& signals = twin->signals();
  for (int i = 0; i < 2; ++i) {
    tally->Compare("force_N", sample, out.force_N[i], builtin.u_cmd[i]);
    tally->Compare("sigma", sample, signals[0 + i], builtin.sigma[i]);
    tally->Compare("u_eq", sample, signals[2 + i], builtin.u_eq[i]);
    tally->Compare("u_sw", sample, signals[4 + i], builtin.u_sw[i]);
    tally->Compare("psi", sample, signals[6 + i], builtin.psi[i]);
  }
}

TEST(NgoHongSmcC, DescribesTheBuiltInLawsGains) {
  const cranebench_law* law = Twin();
  ASSERT_NE(law, nullptr);
  EXPECT_STREQ(law->name, "ngo-hong-smc-c");
  // The built-in defaults, (37) and (39), in the twin's slots.
  EXPECT_EQ(DefaultGains(*law), TwinGains(ControllerGains{}));
  // The same keys as the built-in law's (include_reference_acceleration excepted: always on).
  std::vector<std::string> keys;
  for (uint32_t i = 0; i < law->field_count; ++i) keys.emplace_back(law->fields[i].key);
  std::vector<std::string> builtin;
  for (std::string_view key : GainKeysOf(ControlLaw::kNgoHongSmc)) {
    if (key == "include_reference_acceleration" || key == "force_limit_N" ||
        key == "delay_samples") {
      continue;  // always on in the twin; the actuator's (the host applies them to every law)
    }
    builtin.emplace_back(key);
  }
  EXPECT_EQ(keys, builtin);
  EXPECT_TRUE(ControllerGains{}.include_reference_acceleration);
}

TEST(NgoHongSmcC, RefusesASurfaceAgainstCondition14) {
  const cranebench_law* law = Twin();
  ASSERT_NE(law, nullptr);
  ControllerGains gains;
  gains.surface.lambda3[1] = 16.0;  // λ32/λ22 < 0
  LawRun run(*law, TwinGains(gains));
  EXPECT_EQ(run.Init(ToCrane(gains.nominal)), CRANEBENCH_FAILED);
  EXPECT_EQ(run.message(), "lambda3/1: must have the sign of lambda2/1 (condition (14)), got 16");
  EXPECT_THROW(gains.Validate(), ParameterError);
}

// Random states, ship motions, references, gains and nominal cranes (friction and swing damping
// in half of them): the force and the signals bit for bit.
TEST(NgoHongSmcC, SameBitsAsTheBuiltInLawOnRandomSamples) {
  const cranebench_law* law = Twin();
  ASSERT_NE(law, nullptr);
  std::mt19937_64 random(20261224);
  auto uniform = [&](double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(random);
  };
  BitTally tally;
  constexpr long kSamples = 5000;
  for (long k = 0; k < kSamples; ++k) {
    ControllerGains gains;
    if (k % 4 != 0) {  // a quarter at the shipped defaults, the rest drawn
      gains.surface.lambda1 = Vec2(uniform(0.1, 300.0), uniform(0.1, 300.0));
      for (int i = 0; i < 2; ++i) {
        const double l2 = k % 7 == 0 ? 0.0 : uniform(-0.2, 0.2);
        gains.surface.lambda2[i] = l2;
        gains.surface.lambda3[i] = std::copysign(uniform(0.0, 40.0), l2 == 0.0 ? 1.0 : l2);
      }
      gains.k_smc_N = Vec2(uniform(0.0, 300.0), uniform(0.0, 300.0));
      gains.boundary_layer = Vec2(uniform(0.01, 2.0), uniform(0.01, 2.0));
      CraneParameters& p = gains.nominal;
      p.trolley_mass_kg = uniform(0.5, 50.0);
      p.payload_mass_kg = uniform(0.05, 30.0);
      p.rope_length_m = uniform(0.05, 5.0);
      p.crane_height_m = uniform(0.1, 10.0);
      p.gravity_mps2 = uniform(1.0, 20.0);
      if (k % 2 == 1) {
        p.trolley_viscous_friction_Nspm = uniform(0.0, 5.0);
        p.trolley_coulomb_friction_N = uniform(0.0, 2.0);
        p.coulomb_smoothing_mps = uniform(1e-4, 1e-1);
        p.swing_damping_Nmsprad = uniform(0.0, 0.5);
      }
    }
    ASSERT_NO_THROW(gains.Validate());
    LawRun twin(*law, TwinGains(gains));
    ASSERT_EQ(twin.Init(ToCrane(gains.nominal)), CRANEBENCH_OK) << twin.message();

    Measurement m;
    m.t = uniform(0.0, 100.0);
    m.q = Vec4(uniform(-1.0, 2.0), uniform(-1.0, 2.0), uniform(-1.4, 1.4), uniform(-1.4, 1.4));
    m.qd = Vec4(uniform(-3.0, 3.0), uniform(-3.0, 3.0), uniform(-8.0, 8.0), uniform(-8.0, 8.0));
    if (k % 5 == 0) m.q[2] = m.q[3] = m.qd[2] = m.qd[3] = 0.0;  // hanging still: exact zeros
    if (k % 3 != 0) {                                           // a third with the ship still
      ShipState& s = m.ship;
      s.roll = uniform(-0.3, 0.3), s.roll_rate = uniform(-0.5, 0.5), s.roll_acc = uniform(-2, 2);
      s.pitch = uniform(-0.3, 0.3), s.pitch_rate = uniform(-0.5, 0.5);
      s.pitch_acc = uniform(-2.0, 2.0);
      s.heave = uniform(-2.0, 2.0), s.heave_rate = uniform(-2.0, 2.0);
      s.heave_acc = uniform(-5.0, 5.0);
    }
    ReferenceSample ref;
    ref.inertial = Vec2(uniform(-1.0, 2.0), uniform(-1.0, 2.0));
    ref.position = Vec2(uniform(-1.0, 2.0), uniform(-1.0, 2.0));
    ref.velocity = Vec2(uniform(-1.0, 1.0), uniform(-1.0, 1.0));
    ref.acceleration = Vec2(uniform(-3.0, 3.0), uniform(-3.0, 3.0));
    if (k % 11 == 0) ref.position = m.q.head<2>(), ref.velocity = m.qd.head<2>();  // e = ė = 0
    CompareSample(gains, &twin, m, ref, k, &tally);
  }
  EXPECT_EQ(tally.compared, kSamples * 10);
  EXPECT_EQ(tally.differing, 0) << tally.differing << " of " << tally.compared
                                << " values differ, at most " << tally.max_ulps
                                << " ulps; the first: " << tally.first;
}

// A trajectory as a run records it: c3-initial-swing's start (0.25, −0.45 rad of swing, 0.42 m
// from the circle) under the built-in law with paper-saturated's 50 N limit, 20 s at 1 kHz, the
// twin fed the same measurements (and its signals kept between steps, as the host keeps them).
TEST(NgoHongSmcC, SameBitsAsTheBuiltInLawAlongAClosedLoopTrajectory) {
  const cranebench_law* law = Twin();
  ASSERT_NE(law, nullptr);
  const ControllerGains gains;  // paper (37), (39)
  const std::vector<LoopSample> samples =
      RunCraneLoop(gains.nominal, Vec4(0.3, 0.0, 0.25, -0.45), 20.0, gains.sample_period_s, 50.0,
                   [&](const Measurement& m, const ReferenceSample& ref) {
                     ControllerMemory memory = InitialMemory(gains);
                     return NgoHongSmcStep(gains, &memory, m, ref, nullptr).u_cmd;
                   });
  ASSERT_EQ(samples.size(), 20001u);
  LawRun twin(*law, TwinGains(gains));
  ASSERT_EQ(twin.Init(ToCrane(gains.nominal), gains.sample_period_s, 50.0), CRANEBENCH_OK);
  BitTally tally;
  for (std::size_t k = 0; k < samples.size(); ++k) {
    CompareSample(gains, &twin, samples[k].measurement, samples[k].reference, static_cast<long>(k),
                  &tally);
  }
  EXPECT_EQ(tally.differing, 0) << tally.differing << " of " << tally.compared
                                << " values differ, at most " << tally.max_ulps
                                << " ulps; the first: " << tally.first;
}

}  // namespace
}  // namespace cranebench::law_test
