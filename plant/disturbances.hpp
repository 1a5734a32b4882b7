// External disturbances of docs/design.md#plant: Q_d = Δ(t) + J_lᵀ F(t).
//   Δ(t): generalized disturbance [N, N, N·m, N·m], matched on x, y and unmatched on δ, θ: a
//         constant plus pulses.
//   F(t): force on the payload in the inertial frame [N] (impact, wind): a constant plus pulses,
//         mapped to generalized forces through the payload Jacobian J_l = ∂p_l/∂q.
// A pulse acts on [start, start + duration); rectangular: peak, half-sine: peak·sin(π τ/duration).
// Pulse edges are breakpoints: the integrator stops exactly there.
#pragma once

#include <vector>

#include "core/types.hpp"

namespace cranebench {

enum class PulseShape { kRectangular, kHalfSine };

// Which value a pulse has exactly at one of its edges. kRight: the pulse acts on
// [start, start + duration) (the value in effect after t). kLeft: the left limit, on
// (start, start + duration]: what an integration step ending at t has seen just before it, so the
// last stage of a step that stops at a pulse edge evaluates the same smooth piece as its others.
enum class PulseSide { kRight, kLeft };

template <int N>
struct Pulse {
  double start_s = 0.0;
  double duration_s = 0.0;
  PulseShape shape = PulseShape::kHalfSine;
  Eigen::Matrix<double, N, 1> peak = Eigen::Matrix<double, N, 1>::Zero();

  double Envelope(double t, PulseSide side = PulseSide::kRight) const;  // 0 outside, [0, 1] inside
};

using GeneralizedPulse = Pulse<4>;
using PayloadForcePulse = Pulse<3>;

struct Disturbances {
  Vec4 constant_generalized = Vec4::Zero();
  std::vector<GeneralizedPulse> generalized_pulses;
  Vec3 constant_payload_force_N = Vec3::Zero();
  std::vector<PayloadForcePulse> payload_pulses;

  Vec4 Generalized(double t, PulseSide side = PulseSide::kRight) const;   // Δ(t)
  Vec3 PayloadForce(double t, PulseSide side = PulseSide::kRight) const;  // F(t), inertial
  Vec4 Total(double t, const Mat34& payload_jacobian, PulseSide side = PulseSide::kRight) const {
    return Generalized(t, side) + payload_jacobian.transpose() * PayloadForce(t, side);
  }

  // Sorted, unique pulse start and end times.
  std::vector<double> Breakpoints() const;
  // Throws ParameterError naming the field, e.g. "payload_pulses/0/duration_s".
  void Validate() const;
};

}  // namespace cranebench
