// laws/lqr/lqr.cpp through cranebench/law.h (dlopen, as the host opens it): its description and
// fields (R > 0 by the field's range, checked by the host's own range check), init's refusals
// with the field's key, the gain signals equal to the design's K, the command F = F_ff − K x̃ with
// the feedforward from the reference point's inertial acceleration (against finite differences
// of the ship's rotation), the conditional integration, and closed loops on the crane model:
// c3-initial-swing's swing damped under the 50 N limit, a constant target reached, and with
// integral action reached despite a constant force and Coulomb friction the law does not know.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>
#include <string>

#include "controllers/law_table.hpp"
#include "controllers/plugin_law.hpp"
#include "core/error.hpp"
#include "core/fields.hpp"
#include "crane_loop.hpp"
#include "law_library.hpp"
#include "lqr_design.hpp"
#include "plant/crane_model.hpp"

namespace cranebench::law_test {
namespace {

const cranebench_law* Lqr() {
  static const cranebench_law* law = OpenLaw(CRANEBENCH_LAW_LQR);
  return law;
}

lqr::NominalCrane NominalOf(const CraneParameters& p) {
  return {.trolley_mass_kg = p.trolley_mass_kg,
          .payload_mass_kg = p.payload_mass_kg,
          .rope_length_m = p.rope_length_m,
          .gravity_mps2 = p.gravity_mps2,
          .trolley_viscous_friction_Nspm = p.trolley_viscous_friction_Nspm,
          .swing_damping_Nmsprad = p.swing_damping_Nmsprad};
}

// The design of axis i from the law's gain slots, as init makes it.
lqr::ChannelDesign DesignOf(const cranebench_law& law, const std::vector<double>& gains, int i,
                            const CraneParameters& crane, double sample_period_s) {
  const double integral = gains[GainSlot(law, lqr::kIntegralKey) + i];
  const lqr::Weights w{.integral_action = integral > 0.0,
                       .position = gains[GainSlot(law, lqr::kPositionKey) + i],
                       .angle = gains[GainSlot(law, lqr::kAngleKey) + i],
                       .velocity = gains[GainSlot(law, lqr::kVelocityKey) + i],
                       .angle_rate = gains[GainSlot(law, lqr::kAngleRateKey) + i],
                       .integral = integral,
                       .input = gains[GainSlot(law, lqr::kInputKey) + i]};
  lqr::ChannelDesign d;
  char message[256] = "";
  EXPECT_TRUE(lqr::DesignChannel(NominalOf(crane),
                                 i == 0 ? lqr::Channel::kXDelta : lqr::Channel::kYTheta,
                                 sample_period_s, w, &d, message, sizeof message))
      << message;
  return d;
}

TEST(Lqr, DescribesItselfWithPerAxisWeightsAndAStrictlyPositiveR) {
  const cranebench_law* law = Lqr();
  ASSERT_NE(law, nullptr);
  EXPECT_STREQ(law->name, "lqr");
  EXPECT_GT(std::strlen(law->description), 20u);
  const struct {
    const char* key;
    const char* unit;
    double default_value;
  } expected[] = {
      {"q_position_per_m2", "1/m^2", 100.0},       {"q_angle_per_rad2", "1/rad^2", 100.0},
      {"q_velocity_s2_per_m2", "s^2/m^2", 1.0},    {"q_angle_rate_s2_per_rad2", "s^2/rad^2", 1.0},
      {"q_integral_per_m2s2", "1/(m^2 s^2)", 0.0}, {"r_per_N2", "1/N^2", 1e-3}};
  ASSERT_EQ(law->field_count, 6u);
  for (uint32_t i = 0; i < law->field_count; ++i) {
    const cranebench_field& f = law->fields[i];
    EXPECT_STREQ(f.key, expected[i].key);
    EXPECT_STREQ(f.unit, expected[i].unit) << f.key;
    EXPECT_EQ(f.shape, static_cast<uint32_t>(CRANEBENCH_PER_AXIS)) << f.key;
    EXPECT_EQ(f.tunable, 1u) << f.key;
    EXPECT_EQ(f.default_value[0], expected[i].default_value) << f.key;
    EXPECT_EQ(f.default_value[1], expected[i].default_value) << f.key;
    EXPECT_EQ(f.minimum, 0.0) << f.key;
    EXPECT_EQ(f.maximum, HUGE_VAL) << f.key;
    // R alone excludes its minimum: R = 0 is no LQR problem (the gain (R + BᵀPB)⁻¹BᵀPA would
    // stand on the weights alone and the force be unbounded).
    EXPECT_EQ(f.minimum_exclusive, i == 5 ? 1u : 0u) << f.key;
    EXPECT_EQ(f.maximum_exclusive, 0u) << f.key;
  }
  ASSERT_EQ(law->signal_count, 3u);
  EXPECT_STREQ(law->signals[0].name, "gain_x");
  EXPECT_EQ(law->signals[0].columns, 5u);
  EXPECT_STREQ(law->signals[1].name, "gain_y");
  EXPECT_EQ(law->signals[1].columns, 5u);
  EXPECT_STREQ(law->signals[2].name, "integral");
  EXPECT_EQ(law->signals[2].columns, 2u);
  EXPECT_GT(law->memory_size, 0u);
  EXPECT_LE(law->memory_size, 1024u);
}

// The host's loader and its range check (the one the gain-set reader runs) on the law's fields.
TEST(Lqr, TheHostRefusesAZeroRByTheFieldsRange) {
  ControlLaw law;
  std::string reason;
  ASSERT_TRUE(ResolveControlLaw(CRANEBENCH_LAW_LQR, {}, &law, &reason)) << reason;
  const PluginGainTable table{LawOf(law).plugin};
  std::vector<double> values = table.law->default_gains;
  EXPECT_NO_THROW(CheckTableRanges(values, table));
  values[GainSlot(*Lqr(), "r_per_N2") + 1] = 0.0;
  try {
    CheckTableRanges(values, table);
    ADD_FAILURE() << "R = 0 passed the range check";
  } catch (const ParameterError& e) {
    EXPECT_STREQ(e.what(), "r_per_N2/1: must be > 0, got 0");
  }
  values[GainSlot(*Lqr(), "r_per_N2") + 1] = 1e-300;
  EXPECT_NO_THROW(CheckTableRanges(values, table));
}

TEST(Lqr, RefusesWeightsWithoutAStabilisingGainNamingTheField) {
  const cranebench_law* law = Lqr();
  ASSERT_NE(law, nullptr);
  std::vector<double> gains = DefaultGains(*law);
  gains[GainSlot(*law, "q_position_per_m2") + 1] = 0.0;
  LawRun run(*law, gains);
  EXPECT_EQ(run.Init(ToCrane(CraneParameters{})), CRANEBENCH_FAILED);
  EXPECT_EQ(run.message(),
            "q_position_per_m2/1: with a zero weight on the trolley position (and no integral "
            "action) the position mode (an integrator at z = 1) is not detectable, so no "
            "stabilising LQR gain exists");
  // With integral action on that axis the integral sees the position mode.
  gains[GainSlot(*law, "q_integral_per_m2s2") + 1] = 10.0;
  LawRun with_integral(*law, gains);
  EXPECT_EQ(with_integral.Init(ToCrane(CraneParameters{})), CRANEBENCH_OK)
      << with_integral.message();
}

// A failure of the solver's checks names every weight of the channel, each with its axis.
TEST(Lqr, NamesEveryWeightOfTheAxisWhenTheSolverRefuses) {
  const cranebench_law* law = Lqr();
  ASSERT_NE(law, nullptr);
  std::vector<double> gains = DefaultGains(*law);
  gains[GainSlot(*law, "q_integral_per_m2s2") + 1] = 10.0;
  LawRun run(*law, gains);
  // T_s = π/ω: the sampled model loses the swing (test_lqr_design.cpp).
  const double half_period = std::numbers::pi / std::sqrt(9.81 * 3.73 / (3.0 * 0.32));
  EXPECT_EQ(run.Init(ToCrane(CraneParameters{}), half_period), CRANEBENCH_FAILED);
  EXPECT_EQ(run.message().rfind("q_position_per_m2/0, q_angle_per_rad2/0, q_velocity_s2_per_m2/0, "
                                "q_angle_rate_s2_per_rad2/0, r_per_N2/0: x-delta channel: ",
                                0),
            0u)
      << run.message();
  // With integral action on x (and no position weight: the integral sees it) its weight is named
  // too.
  gains[GainSlot(*law, "q_position_per_m2")] = 0.0;
  gains[GainSlot(*law, "q_integral_per_m2s2")] = 10.0;
  LawRun y_only(*law, gains);
  EXPECT_EQ(y_only.Init(ToCrane(CraneParameters{}), half_period), CRANEBENCH_FAILED);
  EXPECT_EQ(y_only.message().rfind("q_position_per_m2/0, q_angle_per_rad2/0, "
                                   "q_velocity_s2_per_m2/0, q_angle_rate_s2_per_rad2/0, "
                                   "q_integral_per_m2s2/0, r_per_N2/0: x-delta channel: ",
                                   0),
            0u)
      << y_only.message();
}

cranebench_measurement Still(double t) {
  cranebench_measurement m{};
  m.t_s = t;
  return m;
}

// gain_x, gain_y: the design's K (the 5th column 0 without integral action), the same at every
// sample; with integral action on x only, the 5th column of x alone.
TEST(Lqr, GainSignalsAreTheDesignsK) {
  const cranebench_law* law = Lqr();
  ASSERT_NE(law, nullptr);
  const CraneParameters crane;
  for (double integral_x : {0.0, 50.0}) {
    std::vector<double> gains = DefaultGains(*law);
    gains[GainSlot(*law, "q_integral_per_m2s2")] = integral_x;
    gains[GainSlot(*law, "q_angle_per_rad2") + 1] = 500.0;
    LawRun run(*law, gains);
    ASSERT_EQ(run.Init(ToCrane(crane), 2e-3, 50.0), CRANEBENCH_OK) << run.message();
    const lqr::ChannelDesign x = DesignOf(*law, gains, 0, crane, 2e-3);
    const lqr::ChannelDesign y = DesignOf(*law, gains, 1, crane, 2e-3);
    for (int k = 0; k < 3; ++k) {
      cranebench_measurement m = Still(k * 2e-3);
      m.q[0] = 0.01 * k;
      ASSERT_EQ(run.Step(m, cranebench_reference{}), CRANEBENCH_OK);
      const std::vector<double>& s = run.signals();
      for (int j = 0; j < 5; ++j) {
        EXPECT_EQ(s[j], x.riccati.k(j)) << "gain_x " << j;
        EXPECT_EQ(s[5 + j], y.riccati.k(j)) << "gain_y " << j;
      }
    }
    EXPECT_EQ(run.signals()[4] != 0.0, integral_x > 0.0);
    EXPECT_EQ(run.signals()[9], 0.0);
  }
}

// Ship still: F = (m_t + m_p) ä_d − K [a − a_d, u − s ä_d/g, ȧ − ȧ_d, u̇] per axis.
TEST(Lqr, CommandIsTheFeedforwardMinusTheStateFeedback) {
  const cranebench_law* law = Lqr();
  ASSERT_NE(law, nullptr);
  const CraneParameters crane;
  LawRun run(*law, DefaultGains(*law));
  ASSERT_EQ(run.Init(ToCrane(crane), 1e-3, 50.0), CRANEBENCH_OK);
  cranebench_measurement m = Still(0.0);
  m.q[0] = 0.32;
  m.q[1] = 0.25;
  m.q[2] = 0.05;
  m.q[3] = -0.04;
  m.qd[0] = 0.1;
  m.qd[1] = -0.2;
  m.qd[2] = 0.3;
  m.qd[3] = 0.7;
  cranebench_reference ref{};
  ref.position_m[0] = 0.3;
  ref.position_m[1] = 0.42;
  ref.velocity_mps[0] = 0.05;
  ref.velocity_mps[1] = -0.01;
  ref.acceleration_mps2[0] = 0.4;
  ref.acceleration_mps2[1] = -0.3;
  ASSERT_EQ(run.Step(m, ref), CRANEBENCH_OK);
  const std::vector<double>& k = run.signals();
  const double g = 9.81, mass = 3.73;
  for (int i = 0; i < 2; ++i) {
    const double s = i == 0 ? 1.0 : -1.0;
    const double e[4] = {m.q[i] - ref.position_m[i], m.q[2 + i] - s * ref.acceleration_mps2[i] / g,
                         m.qd[i] - ref.velocity_mps[i], m.qd[2 + i]};
    double expected = mass * ref.acceleration_mps2[i];
    for (int j = 0; j < 4; ++j) expected -= k[5 * i + j] * e[j];
    EXPECT_NEAR(run.output().force_N[i], expected, 1e-12 * std::abs(expected) + 1e-12)
        << "axis " << i;
  }
}

// On the moving ship the feedforward is the force that carries trolley and payload, hanging
// still, along the reference point's inertial path: here p̈ by finite differences of
// p(t) = R(φ(t), ψ(t)) c(t) + z(t) e_Z (plant/crane_model.hpp's ShipRotation). With the swing
// measured at the angle that path hangs it at and the trolley on the reference, the state error is
// zero and F is the feedforward alone.
TEST(Lqr, FeedforwardCarriesTheLoadAlongTheReferencesInertialPath) {
  const cranebench_law* law = Lqr();
  ASSERT_NE(law, nullptr);
  CraneParameters crane;
  crane.trolley_viscous_friction_Nspm = 2.0;
  LawRun run(*law, DefaultGains(*law));
  ASSERT_EQ(run.Init(ToCrane(crane), 1e-3, 50.0), CRANEBENCH_OK);
  cranebench_ship ship{};
  ship.roll_rad = 0.06;
  ship.roll_rate_radps = 0.3;
  ship.roll_acc_radps2 = -0.5;
  ship.pitch_rad = -0.04;
  ship.pitch_rate_radps = -0.2;
  ship.pitch_acc_radps2 = 0.4;
  ship.heave_acc_mps2 = 0.7;
  cranebench_reference ref{};
  ref.position_m[0] = 0.35;
  ref.position_m[1] = 0.2;
  ref.velocity_mps[0] = 0.05;
  ref.velocity_mps[1] = -0.08;
  ref.acceleration_mps2[0] = 0.1;
  ref.acceleration_mps2[1] = 0.2;
  const double h_crane = crane.crane_height_m, g = crane.gravity_mps2;
  auto position = [&](double t) {
    const double roll =
        ship.roll_rad + ship.roll_rate_radps * t + 0.5 * ship.roll_acc_radps2 * t * t;
    const double pitch =
        ship.pitch_rad + ship.pitch_rate_radps * t + 0.5 * ship.pitch_acc_radps2 * t * t;
    Vec3 c(0.0, 0.0, h_crane);
    for (int i = 0; i < 2; ++i) {
      c[i] = ref.position_m[i] + ref.velocity_mps[i] * t + 0.5 * ref.acceleration_mps2[i] * t * t;
    }
    Vec3 p = ShipRotation(roll, pitch) * c;
    p.z() += 0.5 * ship.heave_acc_mps2 * t * t;
    return p;
  };
  const double dt = 1e-4;
  const Vec3 acceleration = (position(dt) - 2.0 * position(0.0) + position(-dt)) / (dt * dt);
  const Vec3 load = acceleration + Vec3(0.0, 0.0, g);
  const Mat3 r = ShipRotation(ship.roll_rad, ship.pitch_rad);
  cranebench_measurement m = Still(0.0);
  m.ship = ship;
  m.q[0] = ref.position_m[0];
  m.q[1] = ref.position_m[1];
  m.q[2] = load.x() / load.z();   // δ: the rope along the load, x–δ
  m.q[3] = -load.y() / load.z();  // θ: y–θ
  m.qd[0] = ref.velocity_mps[0];
  m.qd[1] = ref.velocity_mps[1];
  ASSERT_EQ(run.Step(m, ref), CRANEBENCH_OK);
  for (int i = 0; i < 2; ++i) {
    const double expected = 3.73 * r.col(i).dot(load) + 2.0 * ref.velocity_mps[i];
    EXPECT_NEAR(run.output().force_N[i], expected, 1e-5) << "axis " << i;
    // The crane-frame reading, (m_t + m_p)(ä_d + g r_i) with the swing at s ä_d/g, is far off
    // here: the ship's rates and accelerations move the suspension point.
    const double crane_frame = 3.73 * (ref.acceleration_mps2[i] + g * r(2, i));
    EXPECT_GT(std::abs(expected - crane_frame), 0.1) << "axis " << i;
  }
}

// Conditional integration: with the command beyond the limit against the error, the integral
// holds; inside the limit it sums T_s e; beyond the limit the other way (the feedforward pushing
// the trolley ahead while its error pulls back) it sums too, unwinding.
TEST(Lqr, IntegratesTheErrorUnlessThatWindsTheCommandFurtherPastTheLimit) {
  const cranebench_law* law = Lqr();
  ASSERT_NE(law, nullptr);
  std::vector<double> gains = DefaultGains(*law);
  gains[GainSlot(*law, "q_integral_per_m2s2")] = 100.0;
  const int z = 10;  // the signal `integral`, x
  for (double limit : {HUGE_VAL, 1.0}) {
    LawRun run(*law, gains);
    ASSERT_EQ(run.Init(ToCrane(CraneParameters{}), 1e-3, limit), CRANEBENCH_OK);
    cranebench_measurement m = Still(0.0);
    m.q[0] = 0.05;  // 5 cm ahead of the reference at 0: F ≈ −15 N
    for (int k = 0; k < 50; ++k) {
      ASSERT_EQ(run.Step(m, cranebench_reference{}), CRANEBENCH_OK);
      EXPECT_LT(run.output().force_N[0], -1.0);
      // The value used at step k: k increments of T_s e, or none.
      EXPECT_NEAR(run.signals()[z], limit == 1.0 ? 0.0 : k * 1e-3 * 0.05, 1e-15) << k;
    }
  }
  LawRun run(*law, gains);
  ASSERT_EQ(run.Init(ToCrane(CraneParameters{}), 1e-3, 1.0), CRANEBENCH_OK);
  cranebench_reference ref{};
  ref.acceleration_mps2[0] = 5.0;  // F_ff = 18.65 N, beyond 1 N
  cranebench_measurement m = Still(0.0);
  m.q[0] = 0.01;
  m.q[2] = 5.0 / 9.81;  // the swing at the quasi-static angle: no angle error
  for (int k = 0; k < 20; ++k) {
    ASSERT_EQ(run.Step(m, ref), CRANEBENCH_OK);
    EXPECT_GT(run.output().force_N[0], 1.0);
    EXPECT_NEAR(run.signals()[z], k * 1e-3 * 0.01, 1e-15) << k;
  }
}

// c3-initial-swing (Sea State 3, the paper's circle, 0.25 and −0.45 rad of swing at t = 0, the
// 50 N limit) with the defaults: the swing below 0.02 rad from 2 s and below 0.005 rad from 3 s,
// the trolley on the circle within 1 mm from 10 s; the passive crane still swings 0.4 rad.
TEST(Lqr, DampsTheSwingOfC3InitialSwingUnderTheLimit) {
  const cranebench_law* law = Lqr();
  ASSERT_NE(law, nullptr);
  const CraneParameters crane;
  const Vec4 q0(0.3, 0.0, 0.25, -0.45);
  LawRun run(*law, DefaultGains(*law));
  ASSERT_EQ(run.Init(ToCrane(crane), 1e-3, 50.0), CRANEBENCH_OK);
  double saturated = 0.0;
  const std::vector<LoopSample> controlled = RunCraneLoop(
      crane, q0, 20.0, 1e-3, 50.0, [&](const Measurement& m, const ReferenceSample& ref) -> Vec2 {
        if (run.Step(ToMeasurement(m), ToReference(ref)) != CRANEBENCH_OK) {
          ADD_FAILURE() << run.message();
        }
        const Vec2 u(run.output().force_N[0], run.output().force_N[1]);
        if (u.cwiseAbs().maxCoeff() > 50.0) saturated += 1e-3;
        return u;
      });
  ASSERT_EQ(controlled.size(), 20001u);
  const std::vector<LoopSample> passive =
      RunCraneLoop(crane, q0, 20.0, 1e-3, 50.0,
                   [](const Measurement&, const ReferenceSample&) { return Vec2(0.0, 0.0); });
  EXPECT_GT(PeakSwing(passive, 10.0), 0.4);
  EXPECT_GT(saturated, 0.0);  // the limit is met: the 0.42 m start off the circle and the swing
  EXPECT_LT(saturated, 1.0);
  EXPECT_LT(PeakSwing(controlled, 2.0), 0.02);
  EXPECT_LT(PeakSwing(controlled, 3.0), 0.005);
  double tracking = 0.0;
  for (const LoopSample& s : controlled) {
    if (s.measurement.t >= 10.0) {
      tracking = std::max(tracking, (s.measurement.q.head<2>() - s.reference.position).norm());
    }
  }
  EXPECT_LT(tracking, 1e-3);
}

// A still ship, a constant target, a constant force on each trolley (f_x, f_y) on top of the
// plant's own friction: the samples of q from q0 at rest. RK4 at T_s with the force held, as
// crane_loop.hpp.
std::vector<Vec4> RunStillLoop(const CraneParameters& plant, const Vec4& q0, double duration_s,
                               double force_limit_N, const Vec2& target, const Vec2& disturbance,
                               LawRun* run) {
  auto derivative = [&](double, const Vec4& q, const Vec4& qd, const Vec2& u, Vec4* qdd) {
    CraneModel model;
    ComputeCraneModel(plant, q, qd, ShipState{}, &model);
    *qdd = SolveAcceleration(model, Vec4(u[0] + disturbance[0], u[1] + disturbance[1], 0, 0));
  };
  const double h = 1e-3;
  Vec4 q = q0, qd = Vec4::Zero();
  cranebench_reference ref{};
  ref.position_m[0] = ref.inertial_m[0] = target[0];
  ref.position_m[1] = ref.inertial_m[1] = target[1];
  std::vector<Vec4> out;
  const long steps = std::lround(duration_s / h);
  for (long k = 0; k <= steps; ++k) {
    out.push_back(q);
    Measurement m;
    m.t = static_cast<double>(k) * h;
    m.q = q;
    m.qd = qd;
    if (run->Step(ToMeasurement(m), ref) != CRANEBENCH_OK) {
      ADD_FAILURE() << run->message();
      break;
    }
    const Vec2 u =
        SaturateForce(Vec2(run->output().force_N[0], run->output().force_N[1]), force_limit_N);
    Rk4Step(derivative, m.t, h, u, &q, &qd);
  }
  return out;
}

// From 0.25 and −0.45 rad of swing, 20 cm and 10 cm off a constant target: the swing damped, the
// trolley on the target; with 3 N pushing each trolley and 1.5 N of Coulomb friction (neither in
// the nominal) the defaults settle off it by about 3 N / K_position, integral action on it.
TEST(Lqr, ReachesAConstantTargetAndWithIntegralActionDespiteAConstantForce) {
  const cranebench_law* law = Lqr();
  ASSERT_NE(law, nullptr);
  const CraneParameters nominal;
  CraneParameters rough = nominal;
  rough.trolley_coulomb_friction_N = 1.5;
  rough.coulomb_smoothing_mps = 5e-3;
  const Vec4 q0(0.1, 0.2, 0.25, -0.45);
  const Vec2 target(0.3, 0.3);
  auto final_error = [&](const std::vector<Vec4>& qs) {
    return (qs.back().head<2>() - target).cwiseAbs().maxCoeff();
  };
  auto peak_swing = [](const std::vector<Vec4>& qs, double from_s) {
    double peak = 0.0;
    for (std::size_t k = static_cast<std::size_t>(std::lround(from_s / 1e-3)); k < qs.size(); ++k) {
      peak = std::max({peak, std::abs(qs[k][2]), std::abs(qs[k][3])});
    }
    return peak;
  };
  {
    LawRun run(*law, DefaultGains(*law));
    ASSERT_EQ(run.Init(ToCrane(nominal), 1e-3, 50.0), CRANEBENCH_OK);
    const std::vector<Vec4> qs = RunStillLoop(nominal, q0, 10.0, 50.0, target, Vec2::Zero(), &run);
    EXPECT_LT(peak_swing(qs, 3.0), 0.02);
    EXPECT_LT(final_error(qs), 1e-4);
  }
  const double k_position = DesignOf(*law, DefaultGains(*law), 0, nominal, 1e-3).riccati.k(0);
  {
    LawRun run(*law, DefaultGains(*law));
    ASSERT_EQ(run.Init(ToCrane(nominal), 1e-3, 50.0), CRANEBENCH_OK);
    const std::vector<Vec4> qs = RunStillLoop(rough, q0, 20.0, 50.0, target, Vec2(3.0, 3.0), &run);
    // At rest F = −K_position e balances 3 N (the smoothed Coulomb friction is 0 at rest).
    EXPECT_NEAR(final_error(qs), 3.0 / k_position, 0.1 * 3.0 / k_position);
  }
  {
    std::vector<double> gains = DefaultGains(*law);
    gains[GainSlot(*law, "q_integral_per_m2s2")] = 100.0;
    gains[GainSlot(*law, "q_integral_per_m2s2") + 1] = 100.0;
    LawRun run(*law, gains);
    ASSERT_EQ(run.Init(ToCrane(nominal), 1e-3, 50.0), CRANEBENCH_OK);
    const std::vector<Vec4> qs = RunStillLoop(rough, q0, 20.0, 50.0, target, Vec2(3.0, 3.0), &run);
    EXPECT_LT(peak_swing(qs, 4.0), 0.02);
    EXPECT_LT(final_error(qs), 1e-4);
    // The integral holds the disturbance: F = −K_z z = −3 N at rest.
    const double k_z = DesignOf(*law, gains, 0, nominal, 1e-3).riccati.k(4);
    EXPECT_NEAR(run.signals()[10] * k_z, 3.0, 0.05);
  }
}

}  // namespace
}  // namespace cranebench::law_test
