#include "plant/disturbances.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "core/error.hpp"
#include "core/format.hpp"

namespace cranebench {

template <int N>
double Pulse<N>::Envelope(double t, PulseSide side) const {
  const double tau = t - start_s;
  if (side == PulseSide::kRight ? (tau < 0.0 || tau >= duration_s)
                                : (tau <= 0.0 || tau > duration_s)) {
    return 0.0;
  }
  if (shape == PulseShape::kRectangular) return 1.0;
  return std::sin(std::numbers::pi * tau / duration_s);
}

template struct Pulse<3>;
template struct Pulse<4>;

Vec4 Disturbances::Generalized(double t, PulseSide side) const {
  Vec4 out = constant_generalized;
  for (const GeneralizedPulse& p : generalized_pulses) out += p.Envelope(t, side) * p.peak;
  return out;
}

Vec3 Disturbances::PayloadForce(double t, PulseSide side) const {
  Vec3 out = constant_payload_force_N;
  for (const PayloadForcePulse& p : payload_pulses) out += p.Envelope(t, side) * p.peak;
  return out;
}

std::vector<double> Disturbances::Breakpoints() const {
  std::vector<double> out;
  for (const auto& p : generalized_pulses) {
    out.push_back(p.start_s);
    out.push_back(p.start_s + p.duration_s);
  }
  for (const auto& p : payload_pulses) {
    out.push_back(p.start_s);
    out.push_back(p.start_s + p.duration_s);
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

namespace {

template <int N>
void ValidatePulses(const std::vector<Pulse<N>>& pulses, const std::string& name) {
  for (std::size_t i = 0; i < pulses.size(); ++i) {
    const auto& p = pulses[i];
    const std::string prefix = name + "/" + std::to_string(i) + "/";
    if (!std::isfinite(p.start_s) || p.start_s < 0.0) {
      throw ParameterError(prefix + "start_s", "must be >= 0, got " + FormatNumber(p.start_s));
    }
    if (!std::isfinite(p.duration_s) || !(p.duration_s > 0.0)) {
      throw ParameterError(prefix + "duration_s", "must be > 0, got " + FormatNumber(p.duration_s));
    }
    if (!p.peak.allFinite()) throw ParameterError(prefix + "peak", "must be finite");
  }
}

}  // namespace

void Disturbances::Validate() const {
  if (!constant_generalized.allFinite()) {
    throw ParameterError("constant_generalized", "must be finite");
  }
  if (!constant_payload_force_N.allFinite()) {
    throw ParameterError("constant_payload_force_N", "must be finite");
  }
  ValidatePulses(generalized_pulses, "generalized_pulses");
  ValidatePulses(payload_pulses, "payload_pulses");
}

}  // namespace cranebench
