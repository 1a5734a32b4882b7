#include "sim/actuator.hpp"

#include <cmath>

#include "core/error.hpp"
#include "core/format.hpp"

namespace cranebench {

void ActuatorSettings::Validate() const {
  CheckFieldRanges(*this);
}

Actuator::Actuator(const ControllerGains& gains, const ActuatorSettings& settings)
    : force_limit_N_(gains.force_limit_N),
      rate_limited_(std::isfinite(settings.rate_limit_N_per_s)),
      max_step_N_(settings.rate_limit_N_per_s * gains.sample_period_s),
      delay_line_(static_cast<std::size_t>(gains.delay_samples) + 1, Vec2::Zero()) {}

ActuatorOutput Actuator::Step(const Vec2& u_cmd) {
  ActuatorOutput out;
  out.saturated = SaturateForce(u_cmd, force_limit_N_);
  if (rate_limited_) {
    rate_limited_force_ +=
        (out.saturated - rate_limited_force_).cwiseMax(-max_step_N_).cwiseMin(max_step_N_);
  } else {
    rate_limited_force_ = out.saturated;
  }
  const std::size_t slots = delay_line_.size();
  delay_line_[sample_ % slots] = rate_limited_force_;
  // (k − d) mod (d + 1) = (k + 1) mod (d + 1); slots not yet written hold zero.
  out.applied = delay_line_[(sample_ + 1) % slots];
  ++sample_;
  return out;
}

}  // namespace cranebench
