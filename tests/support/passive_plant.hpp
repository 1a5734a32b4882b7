// The passive plant (u = 0) sampled at 1 kHz, and its energy: what the integrator and friction
// tests measure the physics on.
#pragma once

#include <gtest/gtest.h>

#include <cmath>

#include "plant/crane_model.hpp"
#include "plant/integrator.hpp"

namespace cranebench::test_support {

inline constexpr double kPassiveSample_s = 1e-3;

// CVODE at the given tolerances with its own order selection (up to 12): the reference grade.
inline IntegratorSettings ReferenceSettings(double relative_tolerance, double absolute_tolerance) {
  IntegratorSettings s;
  s.relative_tolerance = relative_tolerance;
  s.absolute_tolerance = absolute_tolerance;
  s.max_order = 0;
  return s;
}

// Runs the passive plant from y0 at t = 0 for `duration` s in samples of kPassiveSample_s,
// calling observe(t, y) after each sample (not at t = 0). A failed step fails the test.
template <typename Observe>
void RunPassive(const Plant& plant, const IntegratorSettings& settings, const Vec8& y0,
                double duration, Observe observe) {
  PlantIntegrator integ(plant, settings, 0.0, y0);
  const long n = std::lround(duration / kPassiveSample_s);
  for (long k = 1; k <= n; ++k) {
    const IntegrationStatus st =
        integ.AdvanceTo(static_cast<double>(k) * kPassiveSample_s, Vec2::Zero());
    ASSERT_TRUE(st.ok) << st.reason;
    observe(integ.time(), integ.state());
  }
}

// The total energy of the crane at (t, y).
inline double Energy(const Plant& plant, double t, const Vec8& y) {
  return ComputeEnergy(plant.params(), plant.Observe(t, y).model).total();
}

}  // namespace cranebench::test_support
