// The rig's actuator (docs/design.md#controllers and #simulation): what becomes of the command
// u_cmd,k the controller computes at sample k before it reaches the plant, which holds the result
// over [t_k, t_{k+1}). Per axis, in this order:
//
//   applied_k = D_d[ R(S(u_cmd,k)) ],  S: |u_i| ≤ u_max,
//   R: u_k = u_{k−1} + clamp(S_k − u_{k−1}, −ρ T_s, ρ T_s) per axis (u_{−1} = 0; ρ = ∞: none),
//   D_d: d whole samples of delay (zeros before the first command arrives).
// R and D_d commute (both start from zero), and R keeps |u_i| ≤ u_max.
//
// The settings come from two files, whose keys stay where they are: u_max ("force_limit_N") and d
// ("delay_samples") are in the gain set (ControllerGains, since the proposed law's anti-windup
// reads u_max too), ρ ("actuator": {"rate_limit_N_per_s"}) is in the scenario (ActuatorSettings).
// Actuator is the one place they act.
#pragma once

#include <concepts>
#include <cstddef>
#include <limits>
#include <type_traits>
#include <vector>

#include "controllers/controller.hpp"
#include "core/fields.hpp"

namespace cranebench {

// The scenario's part of the actuator: the drive's slew rate.
struct ActuatorSettings {
  double rate_limit_N_per_s = std::numeric_limits<double>::infinity();  // ρ; ∞ = none

  void Validate() const;  // ParameterError "rate_limit_N_per_s" (the table's range)
};

// The keys of "actuator" (core/fields.hpp).
template <class Self, class Visitor>
requires std::same_as<std::remove_const_t<Self>, ActuatorSettings>
void VisitFields(Self& s, Visitor&& visit) {
  visit(Field("rate_limit_N_per_s",
              "ρ, the per-axis slew-rate limit on the applied force, after the force limit and "
              "before the delay")
            .Unit("N/s")
            .Range(PositiveOrInfinity("(inf = no limit)"))
            .WhenAbsent("no limit"),
        s.rate_limit_N_per_s);
}

// One sample's trip through the actuator.
struct ActuatorOutput {
  Vec2 saturated = Vec2::Zero();  // S(u_cmd,k): what the closed loop's force bound checks
  Vec2 applied = Vec2::Zero();    // D_d[R(S)]: the force the plant holds over [t_k, t_{k+1})
};

// The per-run actuator: the rate limiter's last output and the delay line. Its memory is sized
// once (d + 1 forces); Step neither allocates nor throws.
class Actuator {
 public:
  // u_max, d and T_s from the gain set, ρ from the scenario; both validated by their owners.
  Actuator(const ControllerGains& gains, const ActuatorSettings& settings);

  // The command of the next sample (k = 0, 1, … in call order) through S, R and D_d.
  ActuatorOutput Step(const Vec2& u_cmd);

 private:
  double force_limit_N_;
  bool rate_limited_;
  double max_step_N_;                       // ρ T_s
  Vec2 rate_limited_force_ = Vec2::Zero();  // R's u_{k−1}: the drive starts at rest
  // Ring buffer for the delay: the force applied at sample k was commanded at k − d.
  std::vector<Vec2> delay_line_;
  std::size_t sample_ = 0;  // k
};

}  // namespace cranebench
