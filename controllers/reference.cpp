#include "controllers/reference.hpp"

#include <algorithm>
#include <cmath>

#include "core/error.hpp"
#include "core/format.hpp"
#include "core/jet.hpp"

namespace cranebench {

void ReferenceSettings::Validate() const {
  CheckFieldRanges(*this);
}

namespace {

// Inertial target as jets in t.
void InertialTarget(const ReferenceSettings& s, double t, Jet* X, Jet* Y) {
  switch (s.kind) {
    case ReferenceKind::kCircle: {
      const Jet wt(s.angular_rate_radps * t, s.angular_rate_radps, 0.0);
      const SinCosPair sc = SinCos(wt.v);
      *X = Jet(s.center_m[0]) + Jet(s.radius_m) * Sin(wt, sc);
      *Y = Jet(s.center_m[1]) + Jet(s.radius_m) * Cos(wt, sc);
      return;
    }
    case ReferenceKind::kConstant:
      *X = Jet(s.center_m[0]);
      *Y = Jet(s.center_m[1]);
      return;
    case ReferenceKind::kMove: {
      // Minimum-jerk blend p(τ) = 10τ³ − 15τ⁴ + 6τ⁵, τ = (t − t0)/T clamped to [0, 1].
      const double T = s.move_duration_s;
      const double tau = std::clamp((t - s.move_start_s) / T, 0.0, 1.0);
      Jet blend(1.0, 0.0, 0.0);
      if (tau < 1.0 && tau > 0.0) {
        const double t2 = tau * tau, t3 = t2 * tau, t4 = t3 * tau, t5 = t4 * tau;
        blend = Jet(10 * t3 - 15 * t4 + 6 * t5, (30 * t2 - 60 * t3 + 30 * t4) / T,
                    (60 * tau - 180 * t2 + 120 * t3) / (T * T));
      } else if (tau <= 0.0) {
        blend = Jet(0.0);
      }
      *X = Jet(s.center_m[0]) + Jet(s.move_to_m[0] - s.center_m[0]) * blend;
      *Y = Jet(s.center_m[1]) + Jet(s.move_to_m[1] - s.center_m[1]) * blend;
      return;
    }
  }
}

}  // namespace

ReferenceSample EvaluateReference(const ReferenceSettings& s, double h, double t,
                                  const ShipState& ship) {
  return EvaluateReference(s, h, t, ship, SinCos(ship.roll), SinCos(ship.pitch));
}

ReferenceSample EvaluateReference(const ReferenceSettings& s, double h, double t,
                                  const ShipState& ship, const SinCosPair& sc_phi,
                                  const SinCosPair& sc_psi) {
  Jet X, Y;
  InertialTarget(s, t, &X, &Y);
  const Jet phi(ship.roll, ship.roll_rate, ship.roll_acc);
  const Jet psi(ship.pitch, ship.pitch_rate, ship.pitch_acc);
  // Each angle's sine and cosine once (the same values the per-call sin/cos would give).
  const Jet sin_phi = Sin(phi, sc_phi), cos_phi = Cos(phi, sc_phi);
  const Jet sin_psi = Sin(psi, sc_psi), cos_psi = Cos(psi, sc_psi);
  const Jet y = (Y + Jet(h) * sin_phi) / cos_phi;
  const Jet y_in_x = s.mapping == ReferenceMapping::kExact ? y : Y;
  const Jet x = (X - y_in_x * sin_psi * sin_phi - Jet(h) * sin_psi * cos_phi) / cos_psi;
  ReferenceSample out;
  out.inertial = Vec2(X.v, Y.v);
  out.position = Vec2(x.v, y.v);
  out.velocity = Vec2(x.d, y.d);
  out.acceleration = Vec2(x.dd, y.dd);
  return out;
}

}  // namespace cranebench
