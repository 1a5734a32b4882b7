// The designs the lqr tests check (tests/laws/test_lqr_design.cpp) and lqr_design_dump prints
// for the comparison with SciPy (lqr_vs_scipy.py): the law's defaults with and without integral
// action, rope lengths 0.2–2 m, light and heavy trolleys and payloads, the nominal with damping,
// T_s of 1 ms and 10 ms, and weights from 1e-4 to 1e4. Each is designed for both channels.
#pragma once

#include <vector>

#include "lqr_design.hpp"

namespace cranebench::law_test {

struct LqrCase {
  const char* name;
  lqr::NominalCrane crane;
  double sample_period_s;
  lqr::Weights weights;
};

// Q = diag(position, angle, velocity, angle rate[, integral]), R; integral action where the
// integral weight is > 0.
inline lqr::Weights LqrWeights(double position, double angle, double velocity, double angle_rate,
                               double integral, double input) {
  return {.integral_action = integral > 0.0,
          .position = position,
          .angle = angle,
          .velocity = velocity,
          .angle_rate = angle_rate,
          .integral = integral,
          .input = input};
}

inline lqr::NominalCrane LqrCrane(double trolley_kg, double payload_kg, double rope_m,
                                  double viscous_Nspm = 0.0, double damping_Nmsprad = 0.0) {
  return {.trolley_mass_kg = trolley_kg,
          .payload_mass_kg = payload_kg,
          .rope_length_m = rope_m,
          .gravity_mps2 = 9.81,
          .trolley_viscous_friction_Nspm = viscous_Nspm,
          .swing_damping_Nmsprad = damping_Nmsprad};
}

inline std::vector<LqrCase> LqrCases() {
  const lqr::NominalCrane paper = LqrCrane(3.0, 0.73, 0.32);
  const lqr::Weights defaults = LqrWeights(100, 100, 1, 1, 0, 1e-3);
  const lqr::Weights integral = LqrWeights(100, 100, 1, 1, 100, 1e-3);
  return {
      {"defaults", paper, 1e-3, defaults},
      {"defaults-integral", paper, 1e-3, integral},
      {"defaults-10ms", paper, 1e-2, defaults},
      {"defaults-integral-10ms", paper, 1e-2, integral},
      {"rope-0.2", LqrCrane(3.0, 0.73, 0.2), 1e-3, defaults},
      {"rope-0.5-integral", LqrCrane(3.0, 0.73, 0.5), 1e-3, integral},
      {"rope-1", LqrCrane(3.0, 0.73, 1.0), 1e-3, defaults},
      {"rope-2-10ms", LqrCrane(3.0, 0.73, 2.0), 1e-2, defaults},
      {"rope-2-integral", LqrCrane(3.0, 0.73, 2.0), 1e-3, integral},
      {"payload-heavier-than-trolley", LqrCrane(1.0, 5.0, 0.32), 1e-3, defaults},
      {"heavy-trolley-integral-10ms", LqrCrane(50.0, 2.0, 1.0), 1e-2, integral},
      {"damped-nominal", LqrCrane(3.0, 1.4, 0.2, 5.0, 0.004), 1e-3, defaults},
      {"damped-nominal-integral-10ms", LqrCrane(3.0, 1.4, 0.2, 5.0, 0.004), 1e-2, integral},
      {"position-1e-4", paper, 1e-3, LqrWeights(1e-4, 1, 1, 1, 0, 1)},
      {"angle-1e4", paper, 1e-3, LqrWeights(1, 1e4, 1e-4, 1e-4, 0, 1e-4)},
      {"all-1e4", paper, 1e-3, LqrWeights(1e4, 1e4, 1e4, 1e4, 1e4, 1e4)},
      {"all-1e-4", paper, 1e-2, LqrWeights(1e-4, 1e-4, 1e-4, 1e-4, 1e-4, 1e-4)},
      {"spread-1", paper, 1e-3, LqrWeights(1e4, 1e-4, 1e4, 1e-4, 1e-4, 1e-4)},
      {"spread-2", paper, 1e-2, LqrWeights(1e-4, 1e4, 1e-4, 1e4, 1e4, 1e4)},
      {"cheap-control", paper, 1e-3, LqrWeights(1e4, 1e4, 1, 1, 1e4, 1e-4)},
      // The undamped swing seen through the position weight alone.
      {"position-only", paper, 1e-3, LqrWeights(100, 0, 0, 0, 0, 1e-3)},
      // The position mode seen through the integral alone (q_position = 0 is fine with it).
      {"integral-without-position", paper, 1e-3, LqrWeights(0, 100, 1, 1, 100, 1e-3)},
      // A closed-loop pole at ~1 − 6e-6: some 20 doublings.
      {"slow-position", paper, 1e-3, LqrWeights(1e-4, 0, 0, 0, 0, 1e4)},
  };
}

}  // namespace cranebench::law_test
