// Rig effects in the loop (docs/design.md#plant): the sensors (quantization, seeded noise, filtered
// velocity estimates) and the actuator rate limit, and that the noisy closed loop is deterministic
// whatever runs beside it. Trolley friction and swing damping are the plant's:
// tests/plant/test_friction.cpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <limits>
#include <numbers>
#include <thread>
#include <vector>

#include "core/error.hpp"
#include "plant/crane_model.hpp"
#include "sim/closed_loop.hpp"

namespace cranebench {
namespace {

constexpr double kTs = 1e-3;

// ---------------------------------------------------------------------------------------------
// Sensors

TEST(RigSensors, ExactByDefaultBitForBit) {
  const SensorSettings exact;
  EXPECT_FALSE(exact.any());
  SensorState state(exact);
  const Vec4 q(0.3, 0.1, 0.02, -0.01), qd(0.1, -0.2, 0.3, 0.4);
  const ShipState ship{0.01, 0.02, 0.03, 0.04, 0.05, 0.06, 0.07, 0.08, 0.09};
  const Measurement m = MeasureState(exact, kTs, &state, 1.5, q, qd, ship);
  EXPECT_EQ(m.q, q);
  EXPECT_EQ(m.qd, qd);
  EXPECT_EQ(m.ship.roll, ship.roll);
  EXPECT_EQ(m.ship.pitch_acc, ship.pitch_acc);
  EXPECT_EQ(m.t, 1.5);
}

TEST(RigSensors, QuantizationGivesWholeCountsAndEstimatedVelocities) {
  SensorSettings s;
  s.quantization << 1e-5, 0.0, 2.0 * std::numbers::pi / 4096.0, 0.0;  // x and δ only
  SensorState state(s);
  for (int k = 0; k < 2000; ++k) {
    const double t = k * kTs;
    const Vec4 q(0.3 + 0.1 * std::sin(t), 0.05 * t, 0.2 * std::sin(7.0 * t), 0.01 * t);
    const Vec4 qd(0.1 * std::cos(t), 0.05, 1.4 * std::cos(7.0 * t), 0.01);
    const Measurement m = MeasureState(s, kTs, &state, t, q, qd, ShipState{});
    for (int i : {0, 2}) {
      const double counts = m.q[i] / s.quantization[i];
      EXPECT_NEAR(counts, std::round(counts), 1e-6) << "axis " << i;
      EXPECT_LE(std::abs(m.q[i] - q[i]), 0.5 * s.quantization[i] * (1 + 1e-12)) << "axis " << i;
    }
    // Axes without effects pass exactly, position and velocity.
    EXPECT_EQ(m.q[1], q[1]);
    EXPECT_EQ(m.qd[1], qd[1]);
    EXPECT_EQ(m.q[3], q[3]);
    EXPECT_EQ(m.qd[3], qd[3]);
    if (k == 0) {
      EXPECT_EQ(m.qd[0], 0.0);  // the estimate starts at rest
    }
    if (k > 500) {
      // After 60 filter time constants the estimate follows the true rate, up to the lag
      // (atan(f/f_c) ≈ 0.056 rad at 7 rad/s: 0.08 rad/s of 1.4) and the quantization noise (a count
      // is 1.5 rad/s as a difference, ×α ≈ 0.18 rad/s after the filter; tolerance 0.45).
      EXPECT_NEAR(m.qd[2], qd[2], 0.45) << k;
      EXPECT_NEAR(m.qd[0], qd[0], 0.01) << k;
    }
  }
}

TEST(RigSensors, VelocityFilterIsTheStatedFirstOrderLowPass) {
  // A ramp (the difference is exact): the estimate converges to its slope as 1 − (1 − α)^k. A
  // sinusoid at f: the steady-state gain and lag of D(z)F(z) = (1 − z⁻¹)/T_s ·
  // α/(1 − (1 − α)z⁻¹) at z = e^{iωT_s} (to 1e-6: the fit over whole periods is exact up to the
  // transient e^{−125}), and ≈ 1/√(1 + (f/f_c)²), atan(f/f_c) as the header says (measured 3e-5
  // and 1.3e-4 off at 2 Hz: tolerances 1e-3). Quantization 1e-13 m switches the estimate on
  // (rounding noise ~1e-10 m/s).
  SensorSettings s;
  s.quantization << 1e-13, 0.0, 0.0, 0.0;
  s.velocity_filter_hz = 20.0;
  const double alpha = 1.0 - std::exp(-2.0 * std::numbers::pi * 20.0 * kTs);
  {
    SensorState state(s);
    for (int k = 0; k < 200; ++k) {
      const double t = k * kTs;
      const Measurement m =
          MeasureState(s, kTs, &state, t, Vec4(0.1 + 0.25 * t, 0, 0, 0), Vec4::Zero(), ShipState{});
      // v̂_k = 0.25 (1 − (1 − α)^k): the first difference (k = 0) is zero by construction.
      EXPECT_NEAR(m.qd[0], 0.25 * (1.0 - std::pow(1.0 - alpha, k)), 1e-9) << k;
    }
  }
  const double f = 2.0, w = 2.0 * std::numbers::pi * f;
  SensorState state(s);
  double amplitude = 0.0, lag = 0.0;
  std::vector<double> t_s, v_s;
  for (int k = 0; k < 3000; ++k) {
    const double t = k * kTs;
    const Measurement m =
        MeasureState(s, kTs, &state, t, Vec4(std::sin(w * t), 0, 0, 0), Vec4::Zero(), ShipState{});
    if (k >= 1000) {  // 125 time constants: the start-up transient is gone
      t_s.push_back(t);
      v_s.push_back(m.qd[0]);
    }
  }
  // Fit v̂ = a cos(ωt) + b sin(ωt) over whole periods (4 periods of 500 samples: exact LSQ).
  double a = 0.0, b = 0.0;
  const std::size_t n = 2000;
  for (std::size_t i = 0; i < n; ++i) {
    a += 2.0 / n * v_s[i] * std::cos(w * t_s[i]);
    b += 2.0 / n * v_s[i] * std::sin(w * t_s[i]);
  }
  amplitude = std::hypot(a, b) / w;  // relative to the true rate amplitude ω
  lag = std::atan2(b, a);            // v̂ ∝ cos(ωt − lag)
  const std::complex<double> z = std::polar(1.0, w * kTs);
  const std::complex<double> h = (1.0 - 1.0 / z) / kTs * alpha / (1.0 - (1.0 - alpha) / z);
  std::printf(
      "velocity filter at %.0f Hz: gain %.6f (exact %.6f, approx %.6f), lag %.5f rad "
      "(exact %.5f, approx %.5f)\n",
      f, amplitude, std::abs(h) / w, 1.0 / std::sqrt(1.0 + (f / 20.0) * (f / 20.0)), lag,
      std::numbers::pi / 2.0 - std::arg(h), std::atan(f / 20.0));
  EXPECT_NEAR(amplitude, std::abs(h) / w, 1e-6);
  EXPECT_NEAR(lag, std::numbers::pi / 2.0 - std::arg(h), 1e-6);
  EXPECT_NEAR(amplitude, 1.0 / std::sqrt(1.0 + (f / 20.0) * (f / 20.0)), 1e-3);
  EXPECT_NEAR(lag, std::atan(f / 20.0), 1e-3);
}

TEST(RigSensors, SeededGaussianNoiseHasTheStatedStatistics) {
  // n = 200000 draws per channel: the sample mean's standard error is σ/√n = 0.0022σ (tolerance
  // 0.01σ, 4.5 standard errors), the sample standard deviation's σ/√(2n) = 0.0016σ (tolerance 1 %),
  // and the x–y correlation's 1/√n = 0.0022 (tolerance 0.01).
  SensorSettings s;
  s.noise_std << 2e-4, 1e-4, 0.0, 1e-3;
  s.ship_noise_std_rad = 5e-4;
  s.seed = 42;
  SensorState state(s);
  const int n = 200000;
  double sum[5] = {}, sum2[5] = {}, xy = 0.0;
  for (int k = 0; k < n; ++k) {
    const Measurement m =
        MeasureState(s, kTs, &state, k * kTs, Vec4::Zero(), Vec4::Zero(), ShipState{});
    const double e[5] = {m.q[0], m.q[1], m.q[3], m.ship.roll, m.ship.pitch};
    for (int c = 0; c < 5; ++c) {
      sum[c] += e[c];
      sum2[c] += e[c] * e[c];
    }
    xy += e[0] * e[1];
    EXPECT_EQ(m.q[2], 0.0);  // σ = 0: no noise on δ
  }
  const double sigma[5] = {2e-4, 1e-4, 1e-3, 5e-4, 5e-4};
  for (int c = 0; c < 5; ++c) {
    const double mean = sum[c] / n;
    const double std_dev = std::sqrt(sum2[c] / n - mean * mean);
    EXPECT_NEAR(mean / sigma[c], 0.0, 0.01) << c;
    EXPECT_NEAR(std_dev / sigma[c], 1.0, 0.01) << c;
  }
  EXPECT_NEAR(xy / n / (sigma[0] * sigma[1]), 0.0, 0.01);

  // Same seed → same sequence; another seed → another.
  SensorState a(s), b(s);
  SensorSettings other = s;
  other.seed = 43;
  SensorState c(other);
  int differing = 0;
  for (int k = 0; k < 100; ++k) {
    const Measurement ma = MeasureState(s, kTs, &a, 0, Vec4::Zero(), Vec4::Zero(), ShipState{});
    const Measurement mb = MeasureState(s, kTs, &b, 0, Vec4::Zero(), Vec4::Zero(), ShipState{});
    const Measurement mc = MeasureState(other, kTs, &c, 0, Vec4::Zero(), Vec4::Zero(), ShipState{});
    EXPECT_EQ(ma.q, mb.q);
    EXPECT_EQ(ma.ship.roll, mb.ship.roll);
    differing += ma.q[0] != mc.q[0] ? 1 : 0;
  }
  EXPECT_EQ(differing, 100);
}

TEST(RigSensors, InvalidSettingsNameTheField) {
  auto error = [](const SensorSettings& s) -> std::string {
    try {
      s.Validate(kTs);
    } catch (const ParameterError& e) {
      return e.what();
    }
    return "";
  };
  SensorSettings s;
  EXPECT_EQ(error(s), "");
  s.quantization[2] = -1e-3;
  EXPECT_EQ(error(s), "quantization/delta_rad: must be >= 0, got -0.001");
  s = SensorSettings{};
  s.noise_std[1] = std::numeric_limits<double>::infinity();
  EXPECT_EQ(error(s), "noise_std/y_m: must be >= 0, got inf");
  s = SensorSettings{};
  s.velocity_filter_hz = 500.0;
  EXPECT_EQ(error(s),
            "velocity_filter_hz: must be > 0 and below the Nyquist frequency 500 Hz, got 500");
  s = SensorSettings{};
  s.ship_noise_std_rad = -1.0;
  EXPECT_EQ(error(s), "ship_noise_std_rad: must be >= 0, got -1");
  ActuatorSettings a;
  a.rate_limit_N_per_s = 0.0;
  try {
    a.Validate();
    ADD_FAILURE() << "a zero rate limit was accepted";
  } catch (const ParameterError& e) {
    EXPECT_STREQ(e.what(), "rate_limit_N_per_s: must be > 0 (inf = no limit), got 0");
  }
}

// ---------------------------------------------------------------------------------------------
// Closed loop: actuator rate limit, noisy runs

struct Recorder : SampleSink {
  std::vector<SampleRecord> samples;
  void OnSample(const SampleRecord& r) override { samples.push_back(r); }
};

ClosedLoopProblem HarshishProblem(const Plant& plant, ControlLaw law) {
  ClosedLoopProblem p;
  p.plant = &plant;
  p.law = law;
  p.gains.force_limit_N = 50.0;
  p.gains.k_star_min_N = 0.0;
  p.simulation.duration_s = 2.0;
  p.initial_state << 0.3, 0.0, 0.25, -0.45, 0, 0, 0, 0;
  return p;
}

TEST(RigActuator, RateLimitBoundsEachStepAndCommutesWithTheDelay) {
  const Plant plant(CraneParameters{}, ShipMotion::SeaState3(), Disturbances{});
  ClosedLoopProblem p = HarshishProblem(plant, ControlLaw::kNgoHongSmc);
  p.actuator.rate_limit_N_per_s = 2000.0;  // 2 N per sample
  p.gains.delay_samples = 2;
  Recorder rec;
  ASSERT_EQ(RunClosedLoop(p, &rec).status, RunStatus::kOk);
  // An independent model of the actuator chain: saturate, rate-limit, delay.
  Vec2 limited = Vec2::Zero();
  std::vector<Vec2> chain;
  int rate_active = 0;
  for (std::size_t k = 0; k < rec.samples.size(); ++k) {
    const Vec2 target = SaturateForce(rec.samples[k].control.u_cmd, 50.0);
    for (int i = 0; i < 2; ++i) {
      const double step = std::clamp(target[i] - limited[i], -2.0, 2.0);
      rate_active += std::abs(target[i] - limited[i]) > 2.0 ? 1 : 0;
      limited[i] += step;
    }
    chain.push_back(limited);
    const Vec2 expected = k < 2 ? Vec2::Zero() : chain[k - 2];
    // The loop computes the step as clamp of the difference with ρT_s = 2000 · 1e-3: same bits.
    EXPECT_EQ(rec.samples[k].u_applied, expected) << "sample " << k;
    if (k > 0) {
      EXPECT_LE((rec.samples[k].u_applied - rec.samples[k - 1].u_applied).cwiseAbs().maxCoeff(),
                2.0 + 1e-12);
    }
    EXPECT_LE(rec.samples[k].u_applied.cwiseAbs().maxCoeff(), 50.0);
  }
  EXPECT_GT(rate_active, 100);  // the limit shaped the force
}

TEST(RigActuator, NoRateLimitIsTheForceLimitAloneBitForBit) {
  const Plant plant(CraneParameters{}, ShipMotion::SeaState3(), Disturbances{});
  const ClosedLoopProblem p = HarshishProblem(plant, ControlLaw::kProposedAsmc);
  ASSERT_FALSE(std::isfinite(p.actuator.rate_limit_N_per_s));
  Recorder rec;
  ASSERT_EQ(RunClosedLoop(p, &rec).status, RunStatus::kOk);
  for (const SampleRecord& r : rec.samples) {
    EXPECT_EQ(r.u_applied, SaturateForce(r.control.u_cmd, 50.0));
    EXPECT_EQ(r.measured.q, r.q);
    EXPECT_EQ(r.measured.qd, r.qd);
  }
}

SensorSettings RigSensors(std::uint64_t seed) {
  SensorSettings s;
  s.quantization << 1e-5, 1e-5, 2.0 * std::numbers::pi / 4096.0, 2.0 * std::numbers::pi / 4096.0;
  s.noise_std << 2e-5, 2e-5, 5e-4, 5e-4;
  s.ship_noise_std_rad = 3e-4;
  s.seed = seed;
  return s;
}

TEST(RigSensors, RecordedTargetUsesTheTrueAttitudeAndTheControllerTheMeasuredOne) {
  // With IMU noise the controller maps the inertial target through the attitude it measured; the
  // recorded target (the tracking metrics' reference) must be the true one, or the metrics would
  // count the sensor noise as tracking error.
  const Plant plant(CraneParameters{}, ShipMotion::SeaState3(), Disturbances{});
  ClosedLoopProblem p = HarshishProblem(plant, ControlLaw::kNgoHongSmc);
  p.sensors.ship_noise_std_rad = 0.01;
  Recorder rec;
  ASSERT_EQ(RunClosedLoop(p, &rec).status, RunStatus::kOk);
  double max_shift = 0.0;
  for (const SampleRecord& r : rec.samples) {
    const ReferenceSample truth =
        EvaluateReference(p.reference, p.gains.nominal.crane_height_m, r.t, r.ship);
    ASSERT_EQ(r.reference.position, truth.position) << r.t;
    ASSERT_EQ(r.reference.velocity, truth.velocity) << r.t;
    const ReferenceSample seen =
        EvaluateReference(p.reference, p.gains.nominal.crane_height_m, r.t, r.measured.ship);
    max_shift = std::max(max_shift, (seen.position - truth.position).cwiseAbs().maxCoeff());
  }
  // y_d moves by about h·n_φ (h = 0.9 m, n_φ ~ 0.01 rad): the two targets really differ.
  EXPECT_GT(max_shift, 1e-3);
}

TEST(RigSensors, ClosedLoopRefusesInvalidSettingsBeforeAnySample) {
  const Plant plant(CraneParameters{}, ShipMotion::SeaState3(), Disturbances{});
  const auto error = [&](const ClosedLoopProblem& p) -> std::string {
    Recorder rec;
    try {
      RunClosedLoop(p, &rec);
    } catch (const ParameterError& e) {
      EXPECT_TRUE(rec.samples.empty());
      return e.what();
    }
    return "accepted";
  };
  ClosedLoopProblem p = HarshishProblem(plant, ControlLaw::kNgoHongSmc);
  p.sensors.velocity_filter_hz = 0.0;
  EXPECT_EQ(error(p),
            "velocity_filter_hz: must be > 0 and below the Nyquist frequency 500 Hz, got 0");
  p = HarshishProblem(plant, ControlLaw::kNgoHongSmc);
  p.actuator.rate_limit_N_per_s = -1.0;
  EXPECT_EQ(error(p), "rate_limit_N_per_s: must be > 0 (inf = no limit), got -1");
  p = HarshishProblem(plant, ControlLaw::kNgoHongSmc);
  p.simulation.duration_s = 0.0;
  EXPECT_EQ(error(p), "duration_s: must be > 0, got 0");
}

TEST(RigSensors, NoisyClosedLoopIsDeterministicWhateverRunsBesideIt) {
  // The generator and the filters live in each run's state: two runs of the same problem on two
  // threads at once, and one alone, give the same bits; another seed gives another run.
  const Plant plant(CraneParameters{}, ShipMotion::SeaState3(), Disturbances{});
  ClosedLoopProblem p = HarshishProblem(plant, ControlLaw::kZhuKhayatiAsmc);
  p.sensors = RigSensors(7);
  Recorder alone, first, second, other;
  ASSERT_EQ(RunClosedLoop(p, &alone).status, RunStatus::kOk);
  std::thread a([&] { RunClosedLoop(p, &first); });
  std::thread b([&] { RunClosedLoop(p, &second); });
  a.join();
  b.join();
  ClosedLoopProblem q = p;
  q.sensors.seed = 8;
  ASSERT_EQ(RunClosedLoop(q, &other).status, RunStatus::kOk);
  ASSERT_EQ(first.samples.size(), alone.samples.size());
  ASSERT_EQ(second.samples.size(), alone.samples.size());
  bool differs = false;
  for (std::size_t k = 0; k < alone.samples.size(); ++k) {
    EXPECT_EQ(first.samples[k].control.u_cmd, alone.samples[k].control.u_cmd) << k;
    EXPECT_EQ(second.samples[k].q, alone.samples[k].q) << k;
    differs = differs || other.samples[k].control.u_cmd != alone.samples[k].control.u_cmd;
  }
  EXPECT_TRUE(differs);
  // The controller saw the sensors, not the truth: quantized angles, estimated rates.
  const SampleRecord& r = alone.samples[1000];
  const double count = 2.0 * std::numbers::pi / 4096.0;
  EXPECT_NEAR(r.measured.q[kDelta] / count, std::round(r.measured.q[kDelta] / count), 1e-9);
  EXPECT_NE(r.measured.qd[kDelta], r.qd[kDelta]);
  EXPECT_NE(r.measured.ship.roll, r.ship.roll);
  EXPECT_EQ(r.measured.ship.roll_rate, r.ship.roll_rate);
}

}  // namespace
}  // namespace cranebench
