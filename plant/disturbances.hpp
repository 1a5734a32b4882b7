// External disturbances of docs/design.md#plant: Q_d = Δ(t) + J_lᵀ F(t).
//   Δ(t): generalized disturbance [N, N, N·m, N·m], matched on x, y and unmatched on δ, θ: a
//         constant plus pulses.
//   F(t): force on the payload in the inertial frame [N] (impact, wind): a constant plus pulses,
//         mapped to generalized forces through the payload Jacobian J_l = ∂p_l/∂q.
// A pulse acts on [start, start + duration); rectangular: peak, half-sine: peak·sin(π τ/duration).
// Pulse edges are breakpoints: the integrator stops exactly there.
#pragma once

#include <array>
#include <cstdint>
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

// Σ_i envelope_i(t)·peak_i over a list of pulses, in the list's order: the definition of
// Disturbances::Generalized and PayloadForce (O(P) per evaluation).
template <int N>
Eigen::Matrix<double, N, 1> AddPulses(Eigen::Matrix<double, N, 1> out,
                                      const std::vector<Pulse<N>>& pulses, double t,
                                      PulseSide side) {
  for (const Pulse<N>& p : pulses) out += p.Envelope(t, side) * p.peak;
  return out;
}

// AddPulses in O(log P + k) per evaluation, k the pulses that can act at t, and bit for bit the
// same sum: P pulses evaluated at every right-hand side made a run with thousands of pulses
// quadratic (P evaluations × the steps the P breakpoints add). An interval index (a segment tree
// over the pulse edges) gives the pulses whose closed span, slightly widened at the end, holds t;
// they are added in list order, and a pulse left out (its envelope exactly 0) could only have
// turned a −0 sum into +0, which is restored. Short lists are summed directly.
template <int N>
class PulseIndex {
 public:
  PulseIndex() = default;
  explicit PulseIndex(std::vector<Pulse<N>> pulses);  // Validate()d pulses
  Eigen::Matrix<double, N, 1> Add(Eigen::Matrix<double, N, 1> out, double t, PulseSide side) const;

 private:
  std::size_t Slot(double t) const;

  std::vector<Pulse<N>> pulses_;
  std::vector<double> edges_;  // sorted unique starts and widened ends
  std::size_t leaves_ = 0;     // a power of two ≥ 2·edges + 1 slots (each edge, each gap)
  std::vector<std::vector<std::uint32_t>> nodes_;  // 2·leaves_: the pulses covering each node
  std::array<std::size_t, N> positive_peaks_{};    // pulses whose peak component is not −0/−x
};

// Δ(t) and F(t) of a Disturbances through PulseIndex: what the plant evaluates.
class DisturbanceIndex {
 public:
  DisturbanceIndex() = default;
  explicit DisturbanceIndex(const Disturbances& d);  // a Validate()d one
  Vec4 Generalized(double t, PulseSide side = PulseSide::kRight) const {
    return generalized_.Add(constant_generalized_, t, side);
  }
  Vec3 PayloadForce(double t, PulseSide side = PulseSide::kRight) const {
    return payload_.Add(constant_payload_force_N_, t, side);
  }
  Vec4 Total(double t, const Mat34& payload_jacobian, PulseSide side = PulseSide::kRight) const {
    return Generalized(t, side) + payload_jacobian.transpose() * PayloadForce(t, side);
  }

 private:
  Vec4 constant_generalized_ = Vec4::Zero();
  Vec3 constant_payload_force_N_ = Vec3::Zero();
  PulseIndex<4> generalized_;
  PulseIndex<3> payload_;
};

}  // namespace cranebench
