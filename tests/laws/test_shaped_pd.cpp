// laws/shaped_pd through cranebench/law.h (dlopen, as cranebench opens it): its description, init's
// refusals naming the field, the `shaper` signal against the design library, the pendulum's mode
// against the crane model's swing equation, and in a closed loop on the crane model with the ship
// still: a point-to-point move leaves far less swing shaped than unshaped, and a swing present at
// t = 0 is not removed (the law has no swing feedback: the documented limitation).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>

#include "crane_loop.hpp"
#include "law_library.hpp"
#include "shaper.hpp"

namespace cranebench::law_test {
namespace {

namespace sp = cranebench::shaped_pd;

const cranebench_law* ShapedPd() {
  static const cranebench_law* law = OpenLaw(CRANEBENCH_LAW_SHAPED_PD);
  return law;
}

std::vector<double> Gains(const cranebench_law& law, double shaper) {
  std::vector<double> gains = DefaultGains(law);
  gains[GainSlot(law, "shaper")] = shaper;
  return gains;
}

TEST(ShapedPd, Description) {
  const cranebench_law* law = ShapedPd();
  ASSERT_NE(law, nullptr);
  EXPECT_STREQ(law->name, "shaped-pd");
  const char* keys[] = {"shaper",         "vibration_tolerance", "design_frequency_scale",
                        "kp_N_per_m",     "kd_Ns_per_m",         "feedforward",
                        "initial_history"};
  ASSERT_EQ(law->field_count, 7u);
  for (uint32_t i = 0; i < law->field_count; ++i) EXPECT_STREQ(law->fields[i].key, keys[i]);
  EXPECT_EQ(law->fields[0].tunable, 0u);  // the shaper's kind is not a tuning knob
  EXPECT_EQ(law->fields[2].tunable, 1u);  // the design frequency scale is
  ASSERT_EQ(law->signal_count, 3u);
  EXPECT_STREQ(law->signals[0].name, "shaped_reference");
  EXPECT_EQ(law->signals[0].columns, 2u);
  EXPECT_STREQ(law->signals[1].name, "shaper");
  EXPECT_EQ(law->signals[1].columns, 8u);
  EXPECT_STREQ(law->signals[2].name, "shaper_taps");
  EXPECT_EQ(law->signals[2].columns, 16u);
  EXPECT_LE(law->memory_size, std::size_t{1} << 20);
  EXPECT_EQ(GainSlot(*law, "initial_history"), 8);
}

TEST(ShapedPd, InitNamesTheFieldAtFault) {
  const cranebench_law* law = ShapedPd();
  ASSERT_NE(law, nullptr);
  const cranebench_crane paper = ToCrane(CraneParameters{});
  {
    LawRun run(*law, Gains(*law, 1.5));
    EXPECT_EQ(run.Init(paper), CRANEBENCH_FAILED);
    EXPECT_EQ(run.message(), "shaper: must be an integer (0 none, 1 ZV, 2 ZVD, 3 EI), got 1.5");
  }
  {
    std::vector<double> gains = DefaultGains(*law);
    gains[GainSlot(*law, "kd_Ns_per_m") + 1] = 0.0;
    LawRun run(*law, gains);
    EXPECT_EQ(run.Init(paper), CRANEBENCH_FAILED);
    EXPECT_EQ(run.message(),
              "kd_Ns_per_m/1: must be > 0 when kp_N_per_m/1 > 0 (else the trolley oscillates "
              "undamped), got 0");
  }
  {
    std::vector<double> gains = DefaultGains(*law);
    gains[GainSlot(*law, "initial_history")] = 0.5;
    LawRun run(*law, gains);
    EXPECT_EQ(run.Init(paper), CRANEBENCH_FAILED);
    EXPECT_EQ(run.message().rfind("initial_history: ", 0), 0u) << run.message();
  }
  {
    // A 100 m rope swings with a period of 20 s: ZVD lasts 20 s, past the 16.4 s the law keeps at
    // 1 kHz; at 100 Hz the same rope fits.
    CraneParameters long_rope;
    long_rope.rope_length_m = 100.0;
    LawRun run(*law, DefaultGains(*law));
    EXPECT_EQ(run.Init(ToCrane(long_rope), 1e-3), CRANEBENCH_FAILED);
    EXPECT_EQ(run.message().rfind("shaper: the shaper lasts 20.06", 0), 0u) << run.message();
    EXPECT_NE(run.message().find("rope_length_m 100"), std::string::npos) << run.message();
    LawRun slow(*law, DefaultGains(*law));
    EXPECT_EQ(slow.Init(ToCrane(long_rope), 1e-2), CRANEBENCH_OK) << slow.message();
  }
  {
    // ω = 5 ω_n puts ZVD's impulses 0.11 s apart, closer than 4 samples of 50 ms.
    std::vector<double> gains = DefaultGains(*law);
    gains[GainSlot(*law, "design_frequency_scale")] = 5.0;
    LawRun run(*law, gains);
    EXPECT_EQ(run.Init(paper, 0.05), CRANEBENCH_FAILED);
    EXPECT_EQ(run.message().rfind("design_frequency_scale: ", 0), 0u) << run.message();
  }
  {
    // EI on a damped swing beyond its curve fit's accepted range (ζ = 0.25).
    CraneParameters damped;
    damped.swing_damping_Nmsprad =
        0.25 * 2.0 * damped.payload_mass_kg * 0.32 * 0.32 * std::sqrt(9.81 / 0.32);
    LawRun run(*law, Gains(*law, 3.0));
    EXPECT_EQ(run.Init(ToCrane(damped)), CRANEBENCH_FAILED);
    EXPECT_EQ(
        run.message().rfind("shaper: EI for a damped mode is a curve fit, accepted for ζ ≤ 0.2", 0),
        0u)
        << run.message();
  }
}

// V beyond the damped EI fit's range names vibration_tolerance (undamped, any V in (0, 1) is
// exact).
TEST(ShapedPd, DampedEiRefusesAToleranceBeyondItsFit) {
  const cranebench_law* law = ShapedPd();
  ASSERT_NE(law, nullptr);
  std::vector<double> gains = Gains(*law, 3.0);
  gains[GainSlot(*law, "vibration_tolerance")] = 0.3;
  CraneParameters damped;
  damped.swing_damping_Nmsprad = 0.004;
  LawRun run(*law, gains);
  EXPECT_EQ(run.Init(ToCrane(damped)), CRANEBENCH_FAILED);
  EXPECT_EQ(run.message().rfind("vibration_tolerance: EI for a damped swing", 0), 0u)
      << run.message();
  LawRun undamped(*law, gains);
  EXPECT_EQ(undamped.Init(ToCrane(CraneParameters{})), CRANEBENCH_OK) << undamped.message();
}

// The `shaper` and `shaper_taps` signals are the design library's sequence and sampled filter for
// the nominal pendulum (ω scaled by design_frequency_scale), constant over the run.
TEST(ShapedPd, ShaperSignalIsTheDesign) {
  const cranebench_law* law = ShapedPd();
  ASSERT_NE(law, nullptr);
  CraneParameters crane;
  crane.swing_damping_Nmsprad = 0.004;  // ζ = 0.0185 on the paper's crane
  for (int kind = 0; kind <= 3; ++kind) {
    for (double ts : {1e-3, 1e-2}) {
      std::vector<double> gains = Gains(*law, kind);
      gains[GainSlot(*law, "design_frequency_scale")] = 0.9;
      LawRun run(*law, gains);
      ASSERT_EQ(run.Init(ToCrane(crane), ts), CRANEBENCH_OK) << run.message();
      sp::Mode mode = sp::PendulumMode(9.81, 0.32, 0.73, 0.004);
      mode.natural_frequency_radps *= 0.9;
      sp::ImpulseSequence design;
      sp::SampledShaper sampled;
      const char* why = nullptr;
      ASSERT_TRUE(sp::DesignShaper(static_cast<sp::ShaperKind>(kind), mode, 0.05, &design, &why));
      ASSERT_TRUE(
          sp::ShapeSampled(design, static_cast<sp::ShaperKind>(kind), mode, ts, &sampled, &why));
      cranebench_measurement m{};
      cranebench_reference ref{};
      for (int k = 0; k < 3; ++k) {
        m.t_s = k * ts;
        ASSERT_EQ(run.Step(m, ref), CRANEBENCH_OK);
        const std::vector<double>& s = run.signals();
        for (int i = 0; i < 4; ++i) {
          EXPECT_EQ(s[2 + i], i < design.count ? design.amplitude[i] : 0.0);
          EXPECT_EQ(s[6 + i], i < design.count ? design.time_s[i] : 0.0);
        }
        for (int j = 0; j < 8; ++j) {
          EXPECT_EQ(s[10 + j], j < sampled.count ? sampled.weight[j] : 0.0);
          EXPECT_EQ(s[18 + j], j < sampled.count ? sampled.delay[j] : 0.0);
        }
      }
    }
  }
}

// The mode the law designs for, against the crane model itself: the δ row of M q̈ + n = [u; 0] at a
// small swing, for any trolley acceleration ẍ, is l δ̈ + (d/(m_p l)) δ̇ + g δ = ẍ to first order, so
// ω_n² = g/l and 2ζω_n = d/(m_p l²); the θ row the same with −ÿ.
TEST(ShapedPd, PendulumModeIsTheCraneModels) {
  CraneParameters crane;
  crane.swing_damping_Nmsprad = 0.01;
  const sp::Mode mode = sp::PendulumMode(crane.gravity_mps2, crane.rope_length_m,
                                         crane.payload_mass_kg, crane.swing_damping_Nmsprad);
  const double wn = mode.natural_frequency_radps, zeta = mode.damping_ratio, l = 0.32;
  const double eps = 1e-7;
  for (double acc : {0.0, 1.0, -2.0}) {
    for (int channel : {0, 1}) {
      const int swing = 2 + channel;
      Vec4 q = Vec4::Zero(), qd = Vec4::Zero();
      q[swing] = eps;
      qd[swing] = 3.0 * eps;
      CraneModel model;
      ComputeCraneModel(crane, q, qd, ShipState{}, &model);
      // δ row: M_δa ä + M_δδ δ̈ + n_δ = 0.
      const double udd =
          -(model.bias[swing] + model.mass(swing, channel) * acc) / model.mass(swing, swing);
      const double sign = channel == 0 ? 1.0 : -1.0;
      const double linear = sign * acc / l - 2.0 * zeta * wn * qd[swing] - wn * wn * q[swing];
      EXPECT_NEAR(udd, linear, 1e-9 * (1.0 + std::abs(acc))) << "channel " << channel;
    }
  }
}

// The ship still, a constant or smooth point-to-point target, RK4 at T_s with the force held and
// limited: the loop of crane_loop.hpp without the ship's motion and the circle.
struct Move {
  Vec2 from = Vec2::Zero(), to = Vec2::Zero();
  double start_s = 0.0, duration_s = 1.0;
};

ReferenceSample MinimumJerk(const Move& move, double t) {
  ReferenceSample r;
  const double s = std::clamp((t - move.start_s) / move.duration_s, 0.0, 1.0);
  const double inside = (t > move.start_s && t < move.start_s + move.duration_s) ? 1.0 : 0.0;
  const double p = s * s * s * (10.0 - 15.0 * s + 6.0 * s * s);
  const double v = inside * 30.0 * s * s * (1.0 - s) * (1.0 - s) / move.duration_s;
  const double a =
      inside * 60.0 * s * (1.0 - s) * (1.0 - 2.0 * s) / (move.duration_s * move.duration_s);
  const Vec2 d = move.to - move.from;
  r.position = move.from + p * d;
  r.velocity = v * d;
  r.acceleration = a * d;
  r.inertial = r.position;
  return r;
}

std::vector<LoopSample> StillShipLoop(const Vec4& q0, const Move& move, double duration_s,
                                      double ts, LawRun* run) {
  const CraneParameters plant;
  auto derivative = [&](double, const Vec4& q, const Vec4& qd, const Vec2& u, Vec4* qdd) {
    CraneModel model;
    ComputeCraneModel(plant, q, qd, ShipState{}, &model);
    *qdd = SolveAcceleration(model, Vec4(u[0], u[1], 0.0, 0.0));
  };
  std::vector<LoopSample> samples;
  Vec4 q = q0, qd = Vec4::Zero();
  const long steps = std::lround(duration_s / ts);
  for (long k = 0; k <= steps; ++k) {
    LoopSample s;
    s.measurement.t = static_cast<double>(k) * ts;
    s.measurement.q = q;
    s.measurement.qd = qd;
    s.reference = MinimumJerk(move, s.measurement.t);
    samples.push_back(s);
    if (run->Step(ToMeasurement(s.measurement), ToReference(s.reference)) != CRANEBENCH_OK) {
      ADD_FAILURE() << run->message();
      break;
    }
    const Vec2 u = SaturateForce(Vec2(run->output().force_N[0], run->output().force_N[1]), 50.0);
    Rk4Step(derivative, s.measurement.t, ts, u, &q, &qd);
  }
  return samples;
}

// A 0.2 m minimum-jerk move on both rails in 1 s (shorter than the 1.13 s swing period: the move
// that excites the payload most), ship still, no initial swing, the law's defaults, 50 N: the
// swing left after the move and the shaper (from 3 s to 10 s) with ZV and ZVD against plain PD.
// They do not reach the ≤ 1e-6 of the linear design: the trolley is a PD loop, not an ideal
// acceleration source, and the payload's reaction moves the loop's swing mode to 0.988 ω_n
// (shaped_pd.cpp), where ZV leaves ~3 % and ZVD ~0.1 %; the ratios are printed.
TEST(ShapedPd, ShapingRemovesTheSwingOfAPointToPointMove) {
  const cranebench_law* law = ShapedPd();
  ASSERT_NE(law, nullptr);
  Move move;
  move.from = Vec2(0.3, 0.3);
  move.to = Vec2(0.5, 0.1);
  move.start_s = 0.2;
  move.duration_s = 1.0;
  const Vec4 q0(0.3, 0.3, 0.0, 0.0);
  double residual[4] = {};
  for (int kind = 0; kind <= 3; ++kind) {
    LawRun run(*law, Gains(*law, kind));
    ASSERT_EQ(run.Init(ToCrane(CraneParameters{}), 1e-3, 50.0), CRANEBENCH_OK) << run.message();
    const std::vector<LoopSample> loop = StillShipLoop(q0, move, 10.0, 1e-3, &run);
    ASSERT_EQ(loop.size(), 10001u);
    residual[kind] = PeakSwing(loop, 3.0, 10.0);
    // Shaped, the trolley arrives: within 1 mm of the target at 10 s (unshaped, the payload's
    // swing of 0.29 rad still pushes it by 2 mm).
    const LoopSample& last = loop.back();
    if (kind > 0) {
      EXPECT_LT((last.measurement.q.head<2>() - move.to).norm(), 1e-3) << "shaper " << kind;
    }
  }
  std::printf(
      "residual swing after a 0.2 m move [rad]: none %.3e, ZV %.3e (ratio %.4f), ZVD "
      "%.3e (ratio %.5f), EI %.3e (ratio %.4f)\n",
      residual[0], residual[1], residual[1] / residual[0], residual[2], residual[2] / residual[0],
      residual[3], residual[3] / residual[0]);
  EXPECT_GT(residual[0], 0.02);  // plain PD: the move swings the payload
  EXPECT_LT(residual[1], 0.1 * residual[0]);
  EXPECT_LT(residual[2], 0.02 * residual[0]);
  EXPECT_LT(residual[3], 0.1 * residual[0]);
}

// The limitation: from δ(0) = 0.25 rad, θ(0) = 0 with a constant target, the shaper has nothing to
// shape (a constant reference passes it unchanged) and the law never reads the swing, so shaped and
// unshaped runs are the same to rounding, and the swing is not removed: after 5 s it is still more
// than half of what it was. What decay there is comes from the trolley loop's kd through the
// payload's reaction, the loop's swing pole at −0.09 /s (τ ≈ 11 s), not from the law: pd-swing,
// with its swing-rate term, has it below 0.02 rad within 2 s (test_pd_swing.cpp).
TEST(ShapedPd, DoesNotRemoveAnInitialSwing) {
  const cranebench_law* law = ShapedPd();
  ASSERT_NE(law, nullptr);
  Move still;
  still.from = still.to = Vec2(0.3, 0.3);
  const Vec4 q0(0.3, 0.3, 0.25, 0.0);
  std::vector<LoopSample> loops[2];
  for (int kind : {0, 2}) {
    LawRun run(*law, Gains(*law, kind));
    ASSERT_EQ(run.Init(ToCrane(CraneParameters{}), 1e-3, 50.0), CRANEBENCH_OK) << run.message();
    loops[kind / 2] = StillShipLoop(q0, still, 10.0, 1e-3, &run);
  }
  ASSERT_EQ(loops[0].size(), loops[1].size());
  for (std::size_t k = 0; k < loops[0].size(); ++k) {
    ASSERT_NEAR(loops[0][k].measurement.q[2], loops[1][k].measurement.q[2], 1e-12) << k;
  }
  const double at_start = PeakSwing(loops[1], 0.0, 1.2);
  const double after_5s = PeakSwing(loops[1], 5.0, 6.2);
  const double after_9s = PeakSwing(loops[1], 8.8, 10.0);
  std::printf(
      "initial swing 0.25 rad under shaped-pd (ZVD): peak %.3f over [0, 1.2] s, %.3f over "
      "[5, 6.2] s, %.3f over [8.8, 10] s\n",
      at_start, after_5s, after_9s);
  EXPECT_NEAR(at_start, 0.25, 1e-3);
  EXPECT_GT(after_5s, 0.5 * 0.25);
  EXPECT_GT(after_9s, 0.08);
  // The decay over 4 s is the linearised loop's, e^{−0.093 · 3.8} = 0.70 per 3.8 s, within 10 %.
  EXPECT_NEAR(after_9s / after_5s, std::exp(-0.093 * 3.8), 0.07);
}

}  // namespace
}  // namespace cranebench::law_test
