// Closed-loop checks: the σ-dynamics (16) along a trajectory, the actuator path, failures as
// data, and no heap allocation in a controller step.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <random>
#include <vector>

#include "sim/closed_loop.hpp"

// Allocation counter for the no-heap test: every operator new in this binary goes through here.
namespace {
std::atomic<long> g_allocations{0};
}  // namespace
void* operator new(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
// GCC cannot see that this operator new is malloc-based and warns about the free below.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
#pragma GCC diagnostic pop

namespace cranebench {
namespace {

struct Recorder : SampleSink {
  std::vector<SampleRecord> samples;
  void OnSample(const SampleRecord& r) override { samples.push_back(r); }
};

Vec8 PaperInitialState(double delta = 0.0, double theta = 0.0) {
  Vec8 y = Vec8::Zero();
  y << 0.3, 0.0, delta, theta, 0, 0, 0, 0;  // (36)
  return y;
}

// The σ-dynamics measured on the plant itself: at every 10th sample instant t_k of a closed-loop
// trajectory, the plant is stepped from x_k by ±h with the held force u_k (one RK4 step each way,
// local error ~h⁵, h = 2 µs), and the central difference (σ(t_k+h) − σ(t_k−h))/2h is compared with
// the controller's Ψ_k + Γ_k u_k. (Differencing σ over a whole sample instead is limited by the
// quadrature error T_s²/12·|f''| of a σ̇ that changes by ~0.3 per ms; at one state it measured
// 1.6e-5 and scaled as T_s².)
struct SigmaDotCheck {
  double worst_error = 0.0;
  double max_sigma_dot = 0.0;
};
SigmaDotCheck CheckSigmaDot(const Plant& plant, const std::vector<SampleRecord>& s,
                            const ControllerGains& g, const ReferenceSettings& ref,
                            bool with_reference_acceleration) {
  SigmaDotCheck out;
  const double h = 2e-6;
  auto sigma_at = [&](double t, const Vec8& y) {
    const ShipState ship = plant.ship().Sample(t);
    const ReferenceSample r = EvaluateReference(ref, g.nominal.crane_height_m, t, ship);
    const Vec2 e_a = y.head<2>() - r.position, ed_a = y.segment<2>(4) - r.velocity;
    // (13), written out again
    return Vec2(ed_a + g.surface.lambda1.cwiseProduct(e_a) +
                g.surface.lambda2.cwiseProduct(y.tail<2>()) +
                g.surface.lambda3.cwiseProduct(y.segment<2>(2)));
  };
  auto rk4 = [&](double t, const Vec8& y, double dt, const Vec2& u) {
    const Vec8 k1 = plant.Derivative(t, y, u);
    const Vec8 k2 = plant.Derivative(t + dt / 2, y + dt / 2 * k1, u);
    const Vec8 k3 = plant.Derivative(t + dt / 2, y + dt / 2 * k2, u);
    const Vec8 k4 = plant.Derivative(t + dt, y + dt * k3, u);
    return Vec8(y + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4));
  };
  for (std::size_t k = 0; k < s.size(); k += 10) {
    const SampleRecord& r = s[k];
    Vec8 y;
    y << r.q, r.qd;
    const Vec2 measured = (sigma_at(r.t + h, rk4(r.t, y, h, r.u_applied)) -
                           sigma_at(r.t - h, rk4(r.t, y, -h, r.u_applied))) /
                          (2 * h);
    CraneModel model;
    ComputeCraneModel(g.nominal, r.q, r.qd, r.ship, &model);
    const SlidingTerms terms =
        ComputeSlidingTerms(Decouple(model), g.surface, Measurement{r.t, r.q, r.qd, r.ship},
                            r.reference, with_reference_acceleration);
    const Vec2 predicted = terms.psi + terms.gamma * r.u_applied;  // (16), Ψ̃ = 0
    out.worst_error = std::max(out.worst_error, (measured - predicted).cwiseAbs().maxCoeff());
    out.max_sigma_dot = std::max(out.max_sigma_dot, measured.cwiseAbs().maxCoeff());
  }
  return out;
}

TEST(ClosedLoop, MeasuredSigmaDotAgreesWithPsiPlusGammaU) {
  // Nominal plant (the controller's model is the truth), ship moving, no disturbances: then (16)
  // holds with Ψ̃ = 0 at every instant.
  const Plant plant(CraneParameters{}, ShipMotion::SeaState3(), Disturbances{});
  ClosedLoopProblem p;
  p.plant = &plant;
  p.law = ControlLaw::kNgoHongSmc;
  p.simulation.duration_s = 20.0;
  p.initial_state = PaperInitialState(0.05, -0.05);
  Recorder rec;
  const RunOutcome o = RunClosedLoop(p, &rec);
  ASSERT_EQ(o.status, RunStatus::kOk) << o.reason;
  const SigmaDotCheck with = CheckSigmaDot(plant, rec.samples, p.gains, p.reference, true);
  const SigmaDotCheck without = CheckSigmaDot(plant, rec.samples, p.gains, p.reference, false);
  std::printf("sigma-dot check: max error %.3e (%.3e without -q''_d); max |sigma-dot| %.3e\n",
              with.worst_error, without.worst_error, with.max_sigma_dot);
  // Central-difference error h²/6·|σ⃛| plus rounding ~1e-16·|σ|/h (σ ≲ 70): measured 2.6e-7 at
  // h = 1e-5 and 1.3e-8 at h = 2e-6 (the h² scaling of the difference, not of the model). The bound
  // 1e-7 + 1e-9·max|σ̇| keeps a 20× margin; the dropped −q̈_a,d term alone is 3.6e-2.
  EXPECT_LE(with.worst_error, 1e-7 + 1e-9 * with.max_sigma_dot);
  EXPECT_GT(without.worst_error, 100.0 * with.worst_error)
      << "dropping -q''_a,d from Psi must be visible in the sigma-dynamics";
}

ControllerGains PaperSaturated() {
  ControllerGains g;
  g.force_limit_N = 50.0;
  g.k_star_min_N = 0.0;
  return g;
}

TEST(ClosedLoop, ForceLimitAndDelayShapeTheAppliedForce) {
  const Plant plant(CraneParameters{}, ShipMotion::SeaState3(), Disturbances{});
  ClosedLoopProblem p;
  p.plant = &plant;
  p.law = ControlLaw::kNgoHongSmc;
  p.gains = PaperSaturated();
  p.gains.delay_samples = 3;
  p.simulation.duration_s = 0.5;
  p.initial_state = PaperInitialState();
  Recorder rec;
  ASSERT_EQ(RunClosedLoop(p, &rec).status, RunStatus::kOk);
  ASSERT_EQ(rec.samples.size(), 501u);
  for (std::size_t k = 0; k < rec.samples.size(); ++k) {
    const Vec2 expected =
        k < 3 ? Vec2::Zero() : SaturateForce(rec.samples[k - 3].control.u_cmd, 50.0);
    EXPECT_EQ(rec.samples[k].u_applied, expected) << "sample " << k;
  }
  EXPECT_GT(rec.samples[10].control.u_cmd.cwiseAbs().maxCoeff(), 50.0);  // the limit was active
}

TEST(ClosedLoop, LiteralPaperGainsBlowUpBothAsmcsAtTheFirstSample) {
  // docs/design.md#controllers: ‖σ(0)‖ ≈ 150 × 0.42 = 63, so K = β(e^63 − 1) ≈ 1e28 N. A fact of
  // the paper's gains.
  const Plant plant(CraneParameters{}, ShipMotion::SeaState3(), Disturbances{});
  for (ControlLaw law : {ControlLaw::kZhuKhayatiAsmc, ControlLaw::kProposedAsmc}) {
    ClosedLoopProblem p;
    p.plant = &plant;
    p.law = law;
    p.simulation.duration_s = 1.0;
    p.initial_state = PaperInitialState();
    Recorder rec;
    const RunOutcome o = RunClosedLoop(p, &rec);
    EXPECT_EQ(o.status, RunStatus::kFailed);
    EXPECT_LE(o.failure_time_s, 0.01);
    EXPECT_NE(o.reason.find("control force non-finite or above 1e+09 N"), std::string::npos)
        << o.reason;
    ASSERT_FALSE(rec.samples.empty());
    EXPECT_GT(rec.samples.front().control.sigma.norm(), 60.0);
    EXPECT_GT(rec.samples.front().control.k_N, 1e26);
  }
}

TEST(ClosedLoop, DivergenceIsAFailureWithTimeAndReason) {
  const Plant plant(CraneParameters{}, ShipMotion{}, Disturbances{});
  ClosedLoopProblem p;
  p.plant = &plant;
  p.law = ControlLaw::kPassive;
  p.simulation.duration_s = 5.0;
  p.simulation.max_swing_rad = 0.3;  // the 0.4 rad initial swing is "beyond" at once
  p.initial_state = PaperInitialState(0.4, 0.0);
  const RunOutcome o = RunClosedLoop(p, nullptr);
  EXPECT_EQ(o.status, RunStatus::kFailed);
  EXPECT_EQ(o.failure_time_s, 0.0);
  EXPECT_NE(o.reason.find("swing angle beyond 0.3 rad"), std::string::npos) << o.reason;
}

TEST(ClosedLoop, ControllerStepDoesNotAllocate) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  ReferenceSettings ref_settings;
  for (ControlLaw law : {ControlLaw::kPassive, ControlLaw::kNgoHongSmc, ControlLaw::kZhuKhayatiAsmc,
                         ControlLaw::kProposedAsmc}) {
    ControllerGains g = PaperSaturated();
    ControllerMemory mem = InitialMemory(g);
    const ShipMotion ship = ShipMotion::SeaState3();
    const long before = g_allocations.load();
    for (int k = 0; k < 1000; ++k) {
      Measurement m;
      m.t = k * 1e-3;
      m.q << 0.3 + u(rng), u(rng), u(rng), u(rng);
      m.qd << u(rng), u(rng), u(rng), u(rng);
      m.ship = ship.Sample(m.t);
      const ReferenceSample r =
          EvaluateReference(ref_settings, g.nominal.crane_height_m, m.t, m.ship);
      const ControlOutput out = ControllerStep(law, g, &mem, m, r);
      ASSERT_TRUE(out.u_cmd.allFinite());
    }
    EXPECT_EQ(g_allocations.load() - before, 0) << ControlLawName(law);
  }
  // The counter works: a vector allocates.
  const long before = g_allocations.load();
  std::vector<double> v(10);
  EXPECT_GT(g_allocations.load() - before, 0);
}

TEST(ClosedLoop, SensorMeasurementDoesNotAllocate) {
  // The rig sensors run in the loop next to the controller step (sim/sensors.hpp): every
  // effect on, the per-run state built before counting.
  SensorSettings s;
  s.quantization << 1e-5, 1e-5, 1.5e-3, 1.5e-3;
  s.noise_std << 2e-5, 2e-5, 5e-4, 5e-4;
  s.ship_noise_std_rad = 3e-4;
  SensorState state(s);
  const ShipMotion ship = ShipMotion::SeaState3();
  const long before = g_allocations.load();
  double checksum = 0.0;
  for (int k = 0; k < 1000; ++k) {
    const double t = k * 1e-3;
    const Vec4 q(0.3 + 0.1 * std::sin(t), 0.1 * t, 0.2 * std::sin(5 * t), 0.1 * std::cos(5 * t));
    const Measurement m = MeasureState(s, 1e-3, &state, t, q, Vec4::Zero(), ship.Sample(t));
    checksum += m.qd.sum() + m.ship.roll;
  }
  EXPECT_TRUE(std::isfinite(checksum));
  EXPECT_EQ(g_allocations.load() - before, 0);
}

}  // namespace
}  // namespace cranebench
