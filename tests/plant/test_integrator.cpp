// Physics of the integrated plant: energy conservation, pendulum frequency, CVODE vs RK4, and
// force pulses that start between two samples.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "core/error.hpp"
#include "plant/integrator.hpp"
#include "support/disturbance_fixtures.hpp"
#include "support/passive_plant.hpp"

namespace cranebench {
namespace {

using test_support::Energy;
using test_support::ReferenceSettings;
using test_support::RunPassive;

constexpr double kSample = test_support::kPassiveSample_s;

Vec8 InitialState(double delta, double theta, double x = 0.3, double y = 0.0) {
  Vec8 y0 = Vec8::Zero();
  y0 << x, y, delta, theta, 0, 0, 0, 0;
  return y0;
}

TEST(Integrator, EnergyIsConservedWithShipStillPassiveUndamped) {
  const Plant plant(CraneParameters{}, ShipMotion{}, Disturbances{});
  const IntegratorSettings tight = ReferenceSettings(1e-12, 1e-14);
  const Vec8 y0 = InitialState(0.5, 0.0);
  const double e0 = Energy(plant, 0.0, y0);
  // Normalise by the swing energy E0 − V(hanging), not by E0 itself: E0 is dominated by the
  // trolley's potential energy at h = 0.9 m, which would make the check ~100× weaker.
  const double e_hanging = Energy(plant, 0.0, InitialState(0.0, 0.0));
  double drift = 0.0;
  RunPassive(plant, tight, y0, 20.0, [&](double t, const Vec8& y) {
    drift = std::max(drift, std::abs(Energy(plant, t, y) - e0));
  });
  const double relative = drift / (e0 - e_hanging);
  std::printf("energy drift over 20 s: %.3e relative to the swing energy %.4f J\n", relative,
              e0 - e_hanging);
  EXPECT_LE(relative, 1e-8);  // docs/design.md#plant
}

TEST(Integrator, EnergyCheckDetectsDissipation) {
  // Negative control: the same measurement must see a tiny swing damping.
  CraneParameters damped;
  damped.swing_damping_Nmsprad = 1e-5;
  const Plant plant(damped, ShipMotion{}, Disturbances{});
  const IntegratorSettings tight = ReferenceSettings(1e-12, 1e-14);
  const Vec8 y0 = InitialState(0.5, 0.0);
  const double e0 = Energy(plant, 0.0, y0);
  double e_end = e0;
  RunPassive(plant, tight, y0, 5.0, [&](double t, const Vec8& y) { e_end = Energy(plant, t, y); });
  EXPECT_GT((e0 - e_end) / e0, 1e-7);
}

// Period from the zero crossings of δ (linear interpolation between samples).
double MeasuredFrequency(const Plant& plant, double delta0, double duration) {
  const IntegratorSettings tight = ReferenceSettings(1e-11, 1e-13);
  std::vector<double> crossings;
  double prev_t = 0.0, prev_d = delta0;
  RunPassive(plant, tight, InitialState(delta0, 0.0), duration, [&](double t, const Vec8& y) {
    const double d = y[kDelta];
    if (prev_d > 0.0 && d <= 0.0)
      crossings.push_back(prev_t + (t - prev_t) * prev_d / (prev_d - d));
    prev_t = t;
    prev_d = d;
  });
  EXPECT_GE(crossings.size(), 3u);
  const double period = (crossings.back() - crossings.front()) / double(crossings.size() - 1);
  return 2.0 * std::numbers::pi / period;
}

TEST(Integrator, SmallAnglePendulumFrequency) {
  // With the trolley pinned (an immovable trolley: m_t → 1e9 kg) the swing is a simple pendulum,
  // ω = √(g/l). Amplitude 1e-3 rad keeps the amplitude correction (≈ θ0²/16 ≈ 6e-8) negligible.
  CraneParameters pinned;
  pinned.trolley_mass_kg = 1e7;
  const double w = MeasuredFrequency(Plant(pinned, ShipMotion{}, Disturbances{}), 1e-3, 10.0);
  const double expected = std::sqrt(pinned.gravity_mps2 / pinned.rope_length_m);
  EXPECT_NEAR(w / expected, 1.0, 1e-3);  // docs/design.md#plant: within 0.1 %

  // A free trolley recoils: ω = √(g (m_t + m_p) / (m_t l)), 11 % above √(g/l) for the paper rig,
  // so the same test tells the two apart.
  const CraneParameters free_trolley;
  const double w_free =
      MeasuredFrequency(Plant(free_trolley, ShipMotion{}, Disturbances{}), 1e-3, 10.0);
  const double expected_free = std::sqrt(
      free_trolley.gravity_mps2 * (free_trolley.trolley_mass_kg + free_trolley.payload_mass_kg) /
      (free_trolley.trolley_mass_kg * free_trolley.rope_length_m));
  EXPECT_NEAR(w_free / expected_free, 1.0, 1e-3);
}

TEST(Integrator, CvodeAndFineRk4AgreeOnShipExcitedSwing) {
  const Plant plant(CraneParameters{}, ShipMotion::SeaState3(), Disturbances{});
  const IntegratorSettings cvode = ReferenceSettings(1e-10, 1e-12);
  IntegratorSettings rk4;
  rk4.method = IntegrationMethod::kRk4;
  rk4.rk4_substeps = 4;  // h = 0.25 ms: RK4 error ~ (h ω)^4 ≪ 1e-9 at ω ≈ 6 rad/s
  std::vector<Vec8> a, b;
  const Vec8 y0 = InitialState(0.1, -0.2);
  RunPassive(plant, cvode, y0, 10.0, [&](double, const Vec8& y) { a.push_back(y); });
  RunPassive(plant, rk4, y0, 10.0, [&](double, const Vec8& y) { b.push_back(y); });
  ASSERT_EQ(a.size(), b.size());
  double worst_angle = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    worst_angle =
        std::max(worst_angle, (a[i].segment<2>(2) - b[i].segment<2>(2)).cwiseAbs().maxCoeff());
  }
  std::printf("CVODE vs RK4 over 10 s: max |d angle| = %.3e rad\n", worst_angle);
  EXPECT_LE(worst_angle, 1e-7);  // issue #2
}

TEST(Integrator, BdfAgreesWithAdams) {
  const Plant plant(CraneParameters{}, ShipMotion::SeaState3(), Disturbances{});
  const IntegratorSettings adams = ReferenceSettings(1e-10, 1e-12);
  IntegratorSettings bdf = adams;
  bdf.method = IntegrationMethod::kBdf;
  Vec8 ya, yb;
  RunPassive(plant, adams, InitialState(0.2, 0.1), 5.0, [&](double, const Vec8& y) { ya = y; });
  RunPassive(plant, bdf, InitialState(0.2, 0.1), 5.0, [&](double, const Vec8& y) { yb = y; });
  EXPECT_LE((ya - yb).cwiseAbs().maxCoeff(), 1e-7);
}

// Total inertial X momentum of trolley + payload with the ship still.
double MomentumX(const Plant& plant, double t, const Vec8& y) {
  const auto s = plant.Observe(t, y);
  return plant.params().trolley_mass_kg * s.model.trolley_velocity.x() +
         plant.params().payload_mass_kg * s.model.payload_velocity.x();
}

TEST(Integrator, ForcePulseBetweenSamplesIsIntegratedFromItsTrueStart) {
  // A rectangular payload force of 5 N along X from t = 12.3 ms for 3.7 ms, both edges between
  // 1 ms samples. With the ship still and no other horizontal force, the X momentum of the system
  // must change by exactly the impulse 5 N × 3.7 ms. A pulse seen only at sample instants would
  // give 4 or 5 ms instead: an error of ≥ 8 %.
  const Disturbances d =
      test_support::OnePayloadPulse(0.0123, 0.0037, PulseShape::kRectangular, Vec3(5.0, 0.0, 0.0));
  for (IntegrationMethod method : {IntegrationMethod::kAdams, IntegrationMethod::kRk4,
                                   IntegrationMethod::kErk, IntegrationMethod::kArkodeErk}) {
    const Plant plant(CraneParameters{}, ShipMotion{}, d);
    IntegratorSettings s = ReferenceSettings(1e-8, 1e-10);  // the figures below: at this tolerance
    s.method = method;
    const Vec8 y0 = InitialState(0.0, 0.0);
    Vec8 y_end;
    RunPassive(plant, s, y0, 0.03, [&](double, const Vec8& y) { y_end = y; });
    const double impulse = MomentumX(plant, 0.03, y_end) - MomentumX(plant, 0.0, y0);
    // CVODE at its default rtol 1e-8 measured 6e-9, the Runge–Kutta methods ~1e-11 (the
    // momentum depends on the angles, so it carries their truncation error). 1e-6 is far below
    // the ≥ 8 % error of a pulse clipped to samples.
    EXPECT_NEAR(impulse / (5.0 * 0.0037), 1.0, 1e-6) << "method " << int(method);
  }
}

TEST(Integrator, HalfSinePulseImpulse) {
  // Half-sine: impulse = 2/π · peak · duration. The payload impact of scenario c4, between samples.
  const Plant plant(
      CraneParameters{}, ShipMotion{},
      test_support::OnePayloadPulse(0.0505, 0.1, PulseShape::kHalfSine, Vec3(6.0, 0.0, 0.0)));
  Vec8 y_end;
  const IntegratorSettings s = ReferenceSettings(1e-8, 1e-10);
  RunPassive(plant, s, InitialState(0.0, 0.0), 0.2, [&](double, const Vec8& y) { y_end = y; });
  const double impulse = MomentumX(plant, 0.2, y_end) - MomentumX(plant, 0.0, InitialState(0, 0));
  EXPECT_NEAR(impulse / (2.0 / std::numbers::pi * 6.0 * 0.1), 1.0, 1e-6);
}

TEST(Integrator, ReportsSolverStatisticsAcrossReinit) {
  const Plant plant(
      CraneParameters{}, ShipMotion::SeaState3(),
      test_support::OnePayloadPulse(0.5, 0.1, PulseShape::kHalfSine, Vec3(1.0, 0.0, 0.0)));
  PlantIntegrator integ(plant, IntegratorSettings{}, 0.0, InitialState(0.1, 0.0));
  long last_steps = 0;
  for (int k = 1; k <= 1000; ++k) {
    ASSERT_TRUE(integ.AdvanceTo(k * kSample, Vec2::Zero()).ok);
    const SolverStats s = integ.stats();
    EXPECT_GE(s.steps, last_steps) << "counters must not reset at a ReInit";
    last_steps = s.steps;
  }
  const SolverStats s = integ.stats();
  EXPECT_EQ(s.reinits, 2);   // pulse start and end
  EXPECT_GE(s.steps, 1000);  // at least one step per sample: stop time at each sample
  EXPECT_GE(s.rhs_evaluations, s.steps);
}

TEST(Integrator, RejectsBadSettingsAndTimes) {
  IntegratorSettings s;
  s.relative_tolerance = -1.0;
  EXPECT_THROW(s.Validate(), ParameterError);
  const Plant plant(CraneParameters{}, ShipMotion{}, Disturbances{});
  PlantIntegrator integ(plant, IntegratorSettings{}, 0.0, InitialState(0, 0));
  EXPECT_FALSE(integ.AdvanceTo(0.0, Vec2::Zero()).ok);
  EXPECT_FALSE(integ.AdvanceTo(0.001, Vec2(std::nan(""), 0.0)).ok);
}

}  // namespace
}  // namespace cranebench
