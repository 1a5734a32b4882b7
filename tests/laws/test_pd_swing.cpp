// examples/laws/pd_swing.cpp through cranebench/law.h: init's rules between fields (and that it
// uses the nominal crane), the per-run memory (the integral), the signals, and in the closed loop
// of c3-initial-swing with its shipped defaults: the swing damped where the passive crane keeps it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "crane_loop.hpp"
#include "law_library.hpp"

namespace cranebench::law_test {
namespace {

const cranebench_law* PdSwing() {
  static const cranebench_law* law = OpenLaw(CRANEBENCH_LAW_PD_SWING);
  return law;
}

cranebench_measurement Still(double t) {
  cranebench_measurement m{};
  m.t_s = t;
  return m;
}

TEST(PdSwing, RefusesAnUndampedTrolleyLoop) {
  const cranebench_law* law = PdSwing();
  ASSERT_NE(law, nullptr);
  std::vector<double> gains = DefaultGains(*law);
  gains[GainSlot(*law, "kd_Ns_per_m") + 1] = 0.0;
  LawRun run(*law, gains);
  EXPECT_EQ(run.Init(ToCrane(CraneParameters{})), CRANEBENCH_FAILED);
  EXPECT_EQ(run.message(),
            "kd_Ns_per_m/1: must be > 0 when kp_N_per_m/1 > 0 (else the trolley oscillates "
            "undamped), got 0");
  // kp = 0 too: nothing to damp.
  gains[GainSlot(*law, "kp_N_per_m") + 1] = 0.0;
  gains[GainSlot(*law, "ki_N_per_ms") + 1] = 0.0;
  LawRun without(*law, gains);
  EXPECT_EQ(without.Init(ToCrane(CraneParameters{})), CRANEBENCH_OK) << without.message();
}

// ki < kp kd / (m_t + m_p): 10 · 10 / 3.73 = 26.8 for the paper's crane, 10 for a 10 kg one.
TEST(PdSwing, BoundsTheIntegralGainByTheNominalMass) {
  const cranebench_law* law = PdSwing();
  ASSERT_NE(law, nullptr);
  std::vector<double> gains = DefaultGains(*law);
  gains[GainSlot(*law, "ki_N_per_ms")] = 20.0;
  LawRun paper(*law, gains);
  EXPECT_EQ(paper.Init(ToCrane(CraneParameters{})), CRANEBENCH_OK) << paper.message();
  CraneParameters heavy;
  heavy.trolley_mass_kg = 9.0;
  heavy.payload_mass_kg = 1.0;
  LawRun run(*law, gains);
  EXPECT_EQ(run.Init(ToCrane(heavy)), CRANEBENCH_FAILED);
  EXPECT_EQ(run.message(),
            "ki_N_per_ms/0: must be < kp·kd/(m_t + m_p) = 10 for the nominal crane (Routh–Hurwitz "
            "of the trolley loop), got 20");
}

// e = 0.1 m on x and nothing else: u = −kp e − ki ∫e, the integral growing by T_s e a step, held
// while the force exceeds the actuator's limit.
TEST(PdSwing, IntegratesTheErrorInItsMemoryUnlessTheForceIsClipped) {
  const cranebench_law* law = PdSwing();
  ASSERT_NE(law, nullptr);
  ASSERT_GT(law->memory_size, 0u);
  std::vector<double> gains = DefaultGains(*law);
  gains[GainSlot(*law, "feedforward")] = 0.0;
  cranebench_reference ref{};
  ref.position_m[0] = -0.1;
  for (double limit : {HUGE_VAL, 0.5}) {
    LawRun run(*law, gains);
    ASSERT_EQ(run.Init(ToCrane(CraneParameters{}), 1e-3, limit), CRANEBENCH_OK);
    double integral = 0.0;
    for (int k = 0; k < 100; ++k) {
      ASSERT_EQ(run.Step(Still(k * 1e-3), ref), CRANEBENCH_OK);
      const double u = -10.0 * 0.1 - 2.0 * integral;
      EXPECT_DOUBLE_EQ(run.output().force_N[0], u) << "step " << k << ", limit " << limit;
      EXPECT_EQ(run.output().force_N[1], 0.0);
      if (!(std::fabs(u) > limit)) integral += 1e-3 * 0.1;
    }
    // 100 steps of 1e-4 m s without a limit; none at 0.5 N (|u| = 1 N throughout).
    EXPECT_NEAR(integral, limit == 0.5 ? 0.0 : 0.01, 1e-15);
  }
}

// The swing term's signs from the model: the trolley accelerates after the payload, −ks δ̇ on x,
// +ks θ̇ on y; the feedforward is (m_t + m_p)(q̈_d + g r) with r the rail's vertical component.
TEST(PdSwing, SwingTermAndFeedforwardSigns) {
  const cranebench_law* law = PdSwing();
  ASSERT_NE(law, nullptr);
  LawRun run(*law, DefaultGains(*law));
  ASSERT_EQ(run.Init(ToCrane(CraneParameters{})), CRANEBENCH_OK);
  cranebench_measurement m = Still(0.0);
  m.qd[2] = 0.2;
  m.qd[3] = 0.2;
  m.ship.roll_rad = 0.1;
  cranebench_reference ref{};
  ref.acceleration_mps2[0] = 1.0;
  ASSERT_EQ(run.Step(m, ref), CRANEBENCH_OK);
  const std::vector<double>& s = run.signals();
  EXPECT_DOUBLE_EQ(s[0], -5.0 * 0.2);  // swing_term x
  EXPECT_DOUBLE_EQ(s[1], 5.0 * 0.2);   // swing_term y
  EXPECT_DOUBLE_EQ(s[2], 3.73 * 1.0);  // feedforward x: ship level in pitch
  EXPECT_DOUBLE_EQ(s[3], 3.73 * 9.81 * std::sin(0.1));
  EXPECT_DOUBLE_EQ(run.output().force_N[0], s[0] + s[2]);
  EXPECT_DOUBLE_EQ(run.output().force_N[1], s[1] + s[3]);
}

// c3-initial-swing (c1-waves' Sea State 3 and circle, 0.25 and −0.45 rad of swing at t = 0, the
// paper-saturated gain set's 50 N limit) with pd-swing's defaults: the swing below 0.02 rad from
// 2 s on and below 0.005 rad (what the ship's motion keeps up: 0.002 rad) from 3 s, the trolley on
// the circle within 2 cm from 10 s; the passive crane still swings 0.5 rad after 10 s.
TEST(PdSwing, DampsTheSwingOfC3InitialSwing) {
  const cranebench_law* law = PdSwing();
  ASSERT_NE(law, nullptr);
  const CraneParameters crane;
  const Vec4 q0(0.3, 0.0, 0.25, -0.45);
  LawRun run(*law, DefaultGains(*law));
  ASSERT_EQ(run.Init(ToCrane(crane), 1e-3, 50.0), CRANEBENCH_OK);
  const std::vector<LoopSample> controlled = RunCraneLoop(
      crane, q0, 20.0, 1e-3, 50.0, [&](const Measurement& m, const ReferenceSample& ref) -> Vec2 {
        if (run.Step(ToMeasurement(m), ToReference(ref)) != CRANEBENCH_OK) {
          ADD_FAILURE() << run.message();
        }
        return Vec2(run.output().force_N[0], run.output().force_N[1]);
      });
  ASSERT_EQ(controlled.size(), 20001u);
  const std::vector<LoopSample> passive =
      RunCraneLoop(crane, q0, 20.0, 1e-3, 50.0,
                   [](const Measurement&, const ReferenceSample&) { return Vec2(0.0, 0.0); });
  EXPECT_GT(PeakSwing(passive, 10.0), 0.4);
  EXPECT_LT(PeakSwing(controlled, 2.0), 0.02);
  EXPECT_LT(PeakSwing(controlled, 3.0), 0.005);
  double tracking = 0.0;
  for (const LoopSample& s : controlled) {
    if (s.measurement.t >= 10.0) {
      tracking = std::max(tracking, (s.measurement.q.head<2>() - s.reference.position).norm());
    }
  }
  EXPECT_LT(tracking, 0.02);
}

}  // namespace
}  // namespace cranebench::law_test
