#include "sim/sensors.hpp"

#include <cmath>
#include <numbers>
#include <string>

#include "core/error.hpp"
#include "core/format.hpp"

namespace cranebench {

void SensorSettings::Validate(double sample_period_s) const {
  CheckFieldRanges(*this);
  const double nyquist = 0.5 / sample_period_s;
  if (!std::isfinite(velocity_filter_hz) || !(velocity_filter_hz > 0.0) ||
      !(velocity_filter_hz < nyquist)) {
    throw ParameterError("velocity_filter_hz", "must be > 0 and below the Nyquist frequency " +
                                                   FormatNumber(nyquist) + " Hz, got " +
                                                   FormatNumber(velocity_filter_hz));
  }
}

Measurement MeasureState(const SensorSettings& settings, double ts, SensorState* state, double t,
                         const Vec4& q, const Vec4& qd, const ShipState& ship) {
  Measurement m{t, q, qd, ship};
  if (!settings.any()) return m;
  for (int i = 0; i < 4; ++i) {
    double v = q[i];
    if (settings.noise_std[i] > 0.0) v += settings.noise_std[i] * state->noise.Next();
    if (settings.quantization[i] > 0.0) {
      v = settings.quantization[i] * std::round(v / settings.quantization[i]);
    }
    m.q[i] = v;
  }
  if (settings.ship_noise_std_rad > 0.0) {
    m.ship.roll += settings.ship_noise_std_rad * state->noise.Next();
    m.ship.pitch += settings.ship_noise_std_rad * state->noise.Next();
  }
  if (!state->started) {
    state->previous_position = m.q;
    state->started = true;
  }
  const double alpha = -std::expm1(-2.0 * std::numbers::pi * settings.velocity_filter_hz * ts);
  for (int i = 0; i < 4; ++i) {
    if (!settings.EstimatesVelocity(i)) continue;
    const double difference = (m.q[i] - state->previous_position[i]) / ts;
    state->velocity_estimate[i] += alpha * (difference - state->velocity_estimate[i]);
    m.qd[i] = state->velocity_estimate[i];
  }
  state->previous_position = m.q;
  return m;
}

}  // namespace cranebench
