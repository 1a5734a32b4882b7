// Rig effects in the plant (docs/design.md#plant): trolley friction and swing damping, checked on
// the passive plant by the energy balance, the Coulomb deceleration and momentum loss, and the
// viscous decay rates.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "plant/crane_model.hpp"
#include "plant/integrator.hpp"
#include "support/passive_plant.hpp"

namespace cranebench {
namespace {

using test_support::Energy;

constexpr double kTs = test_support::kPassiveSample_s;

// The passive plant at 1 kHz with CVODE at the reference grade; observe(t, y) after every sample
// (and at t = 0).
template <typename Observe>
void RunPassive(const Plant& plant, const Vec8& y0, double duration, Observe observe) {
  observe(0.0, y0);
  test_support::RunPassive(plant, test_support::ReferenceSettings(1e-11, 1e-13), y0, duration,
                           observe);
}

// Power dissipated by the rig effects of crane_parameters.hpp at state y.
double DissipatedPower(const CraneParameters& p, const Vec8& y) {
  double power = 0.0;
  for (int axis : {4, 5}) {
    const double v = y[axis];
    power += p.trolley_viscous_friction_Nspm * v * v +
             p.trolley_coulomb_friction_N * v * std::tanh(v / p.coulomb_smoothing_mps);
  }
  return power + p.swing_damping_Nmsprad * (y[6] * y[6] + y[7] * y[7]);
}

TEST(RigFriction, EnergyDecreasesByExactlyTheDissipatedWork) {
  // Ship still, no input: dE/dt = −P ≤ 0 with P the friction and damping power. E never rises
  // (beyond the integrator's ~1e-10 J), and E(0) − E(T) equals ∫P dt (trapezoid at 1 kHz; P has
  // kinks where a trolley velocity crosses zero within v_s, so the quadrature error is ~1e-6 of
  // the work: tolerance 1e-4).
  CraneParameters p;
  p.trolley_viscous_friction_Nspm = 2.0;
  p.trolley_coulomb_friction_N = 0.5;
  p.swing_damping_Nmsprad = 0.01;
  const Plant plant(p, ShipMotion{}, Disturbances{});
  Vec8 y0;
  y0 << 0.3, 0.0, 0.3, -0.2, 0.2, -0.1, 0.0, 0.5;
  double previous_energy = Energy(plant, 0.0, y0), e0 = previous_energy, largest_rise = 0.0;
  double work = 0.0, previous_power = DissipatedPower(p, y0), e_end = e0;
  RunPassive(plant, y0, 10.0, [&](double t, const Vec8& y) {
    if (t == 0.0) return;
    const double e = Energy(plant, t, y), power = DissipatedPower(p, y);
    largest_rise = std::max(largest_rise, e - previous_energy);
    work += 0.5 * kTs * (power + previous_power);
    previous_energy = e;
    previous_power = power;
    e_end = e;
  });
  std::printf("dissipated %.6f J of %.6f J swing+trolley energy; work integral differs by %.2e\n",
              e0 - e_end, e0 - Energy(plant, 0.0, Vec8(Vec8::Zero().eval())), (e0 - e_end) - work);
  EXPECT_LE(largest_rise, 1e-10);
  EXPECT_GT(e0 - e_end, 0.05);  // the effects are not negligible here
  EXPECT_NEAR((e0 - e_end) / work, 1.0, 1e-4);
}

// A trolley whose payload is negligible (1e-6 kg: coupling ~3e-7 of the trolley's dynamics).
CraneParameters LoneTrolley() {
  CraneParameters p;
  p.payload_mass_kg = 1e-6;
  return p;
}

// The crane at x = 0.3 m, at rest but for the trolley's velocity ẋ = v.
Vec8 TrolleyMovingAt(double v) {
  Vec8 y = Vec8::Zero();
  y[0] = 0.3;
  y[4] = v;
  return y;
}

TEST(RigFriction, FrictionOnlyTrolleyDeceleratesAtTheCoulombRate) {
  // ẍ = −(F_c/m_t) tanh(ẋ/v_s): −1 m/s² for F_c = 3 N, m_t = 3 kg while ẋ ≫ v_s = 1 mm/s, so
  // from 0.5 m/s it stops at t = 0.5 s after 0.125 m, then stays (within v_s the smoothed
  // friction is viscous with τ = m_t v_s / F_c = 1 ms).
  CraneParameters p = LoneTrolley();
  p.trolley_coulomb_friction_N = 3.0;
  const Plant plant(p, ShipMotion{}, Disturbances{});
  const Vec8 y0 = TrolleyMovingAt(0.5);
  double worst_rate = 0.0, x_end = 0.0, v_end = 1.0;
  RunPassive(plant, y0, 1.0, [&](double t, const Vec8& y) {
    if (t <= 0.49) worst_rate = std::max(worst_rate, std::abs(y[4] - (0.5 - t)));
    x_end = y[0];
    v_end = y[4];
  });
  std::printf("Coulomb deceleration: worst |v - (v0 - F_c/m_t t)| = %.2e m/s\n", worst_rate);
  // tanh(v/v_s) differs from 1 by 2e^{−20} at v = 10 mm/s; the payload's pull is ~1e-6 N.
  EXPECT_LE(worst_rate, 1e-6);
  EXPECT_NEAR(x_end, 0.3 + 0.125, 1e-5);  // the last ~mm/s of the stop is smoothed over ~1 ms
  EXPECT_LE(std::abs(v_end), 1e-9);
}

TEST(RigFriction, CoulombFrictionTakesMomentumOutOfTheWholeCraneAtItsRate) {
  // With the real payload the trolley's own velocity oscillates, but the ship is still and the
  // rails are the only horizontal force: d/dt (m_t ẋ + m_p Ẋ_p) = −F_c tanh(ẋ/v_s), i.e. −F_c
  // while the trolley keeps moving forward. Checked while ẋ > 20 v_s (tanh = 1 − 8e-18).
  CraneParameters p;
  p.trolley_coulomb_friction_N = 1.5;
  const Plant plant(p, ShipMotion{}, Disturbances{});
  const Vec8 y0 = TrolleyMovingAt(0.6);
  auto momentum = [&](double t, const Vec8& y) {
    const CraneModel m = plant.Observe(t, y).model;
    return p.trolley_mass_kg * m.trolley_velocity[0] + p.payload_mass_kg * m.payload_velocity[0];
  };
  const double p0 = momentum(0.0, y0);
  double worst = 0.0, checked_until = 0.0;
  bool moving = true;
  RunPassive(plant, y0, 1.0, [&](double t, const Vec8& y) {
    moving = moving && y[4] > 20.0 * p.coulomb_smoothing_mps;
    if (!moving) return;
    worst = std::max(worst, std::abs(momentum(t, y) - (p0 - p.trolley_coulomb_friction_N * t)));
    checked_until = t;
  });
  std::printf("momentum vs p0 - F_c t: worst %.2e kg m/s over %.3f s\n", worst, checked_until);
  EXPECT_GT(checked_until, 0.3);
  EXPECT_LE(worst, 1e-8);  // the integrator's tolerance on q̇ times the masses
}

TEST(RigFriction, ViscousFrictionAndSwingDampingDecayAtTheirRates) {
  // Lone trolley, viscous only: ẋ(t) = ẋ0 e^{−c_v t/m_t}.
  {
    CraneParameters p = LoneTrolley();
    p.trolley_viscous_friction_Nspm = 6.0;
    const Plant plant(p, ShipMotion{}, Disturbances{});
    const Vec8 y0 = TrolleyMovingAt(0.4);
    double worst = 0.0;
    RunPassive(plant, y0, 2.0, [&](double t, const Vec8& y) {
      worst = std::max(worst, std::abs(y[4] - 0.4 * std::exp(-2.0 * t)));
    });
    EXPECT_LE(worst, 1e-7);  // relative coupling to the 1e-6 kg payload ~3e-7
  }
  // A pendulum on a trolley too heavy to move (1e6 kg): small swing θ̈ + (c_s/(m_p l²)) θ̇ +
  // (g/l) θ = 0, so the swing energy decays as e^{−c_s t/(m_p l²)} (averaged over a period; the
  // ζ = 0.004 here makes the per-period ripple ~1e-3: measured over 20 whole periods).
  CraneParameters p;
  p.trolley_mass_kg = 1e6;
  p.swing_damping_Nmsprad = 3e-4;
  const Plant plant(p, ShipMotion{}, Disturbances{});
  Vec8 y0 = Vec8::Zero();
  y0 << 0.3, 0.0, 0.0, 0.02, 0.0, 0.0, 0.0, 0.0;
  const double hanging = Energy(plant, 0.0, [] {
    Vec8 y = Vec8::Zero();
    y[0] = 0.3;
    return y;
  }());
  const double period = 2.0 * std::numbers::pi * std::sqrt(p.rope_length_m / p.gravity_mps2);
  const double duration = 20.0 * period;
  double e_end = 0.0;
  const double e0 = Energy(plant, 0.0, y0) - hanging;
  // Sample at whole periods only (the run's last sample is ~0.5 ms off; 1e-4 of the energy).
  RunPassive(plant, y0, std::floor(duration / kTs) * kTs,
             [&](double t, const Vec8& y) { e_end = Energy(plant, t, y) - hanging; });
  const double rate = -std::log(e_end / e0) / duration;
  const double expected =
      p.swing_damping_Nmsprad / (p.payload_mass_kg * p.rope_length_m * p.rope_length_m);
  std::printf("swing energy decay rate %.5f 1/s, expected c_s/(m_p l^2) = %.5f 1/s\n", rate,
              expected);
  EXPECT_NEAR(rate / expected, 1.0, 0.01);
}

}  // namespace
}  // namespace cranebench
