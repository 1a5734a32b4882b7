// Reference trajectory (docs/design.md#reference). The target is given in the inertial frame and
// mapped to the crane frame through the ship attitude, with velocities and accelerations by the
// chain rule.
//
//   circle (35):  X_d = c_X + r sin(ω t),  Y_d = c_Y + r cos(ω t)  (paper: 0.3, 0.3, 0.12, 0.07)
//   constant:     X_d, Y_d fixed
//   move:         point-to-point from P0 to P1 over [t0, t0 + T], minimum-jerk (quintic) profile
//
// Mapping, the inverse of (2):
//   exact (default):   y_d = (Y_d + h sinφ)/cosφ,  x_d = (X_d − y_d sinψ sinφ − h sinψ cosφ)/cosψ
//   paper_eq12:        x_d uses Y_d where y_d belongs, as printed in (12)
#pragma once

#include <concepts>
#include <type_traits>

#include "core/fields.hpp"
#include "core/sincos.hpp"
#include "core/types.hpp"

namespace cranebench {

enum class ReferenceKind { kCircle, kConstant, kMove };
enum class ReferenceMapping { kExact, kPaperEq12 };

inline constexpr FieldChoice kReferenceKindNames[] = {
    {"circle", static_cast<int>(ReferenceKind::kCircle)},
    {"constant", static_cast<int>(ReferenceKind::kConstant)},
    {"move", static_cast<int>(ReferenceKind::kMove)}};
inline constexpr FieldChoice kReferenceMappingNames[] = {
    {"exact", static_cast<int>(ReferenceMapping::kExact)},
    {"paper_eq12", static_cast<int>(ReferenceMapping::kPaperEq12)}};

struct ReferenceSettings {
  ReferenceKind kind = ReferenceKind::kCircle;
  ReferenceMapping mapping = ReferenceMapping::kExact;
  Vec2 center_m = Vec2(0.3, 0.3);    // circle centre, constant target, or move start
  double radius_m = 0.12;            // circle
  double angular_rate_radps = 0.07;  // circle
  Vec2 move_to_m = Vec2(0.3, 0.3);   // move end
  double move_start_s = 0.0;
  double move_duration_s = 10.0;

  void Validate() const;  // ParameterError naming the field: the table's ranges (VisitFields)
};

// The keys of "reference" (core/fields.hpp).
template <class Self, class Visitor>
requires std::same_as<std::remove_const_t<Self>, ReferenceSettings>
void VisitFields(Self& s, Visitor&& visit) {
  visit(
      Field(
          "kind",
          "circle (35): X_d = c_X + r sin(ωt), Y_d = c_Y + r cos(ωt); constant: (c_X, c_Y); move: "
          "minimum-jerk from center_m to move_to_m")
          .Names(kReferenceKindNames),
      s.kind);
  visit(
      Field(
          "mapping",
          "inertial target to crane frame: exact inverse of (2), or (12) as printed (Y_d where y_d "
          "belongs)")
          .Names(kReferenceMappingNames),
      s.mapping);
  visit(Field("center_m", "circle centre, constant target, or move start (X, Y)")
            .Unit("m")
            .Range(Finite()),
        s.center_m);
  visit(Field("radius_m", "circle radius r").Unit("m").Range(NonNegative()), s.radius_m);
  visit(Field("angular_rate_radps", "circle angular rate ω").Unit("rad/s").Range(Finite()),
        s.angular_rate_radps);
  visit(Field("move_to_m", "move end (X, Y)").Unit("m").Range(Finite()), s.move_to_m);
  visit(Field("move_start_s", "move start time t0").Unit("s").Range(Finite()), s.move_start_s);
  visit(Field("move_duration_s", "move duration T").Unit("s").Range(Positive()), s.move_duration_s);
}

struct ReferenceSample {
  Vec2 inertial = Vec2::Zero();      // (X_d, Y_d)
  Vec2 position = Vec2::Zero();      // crane frame q_a,d = (x_d, y_d)
  Vec2 velocity = Vec2::Zero();      // q̇_a,d
  Vec2 acceleration = Vec2::Zero();  // q̈_a,d
};

// The reference at time t for the (measured) ship attitude; h is the crane height.
ReferenceSample EvaluateReference(const ReferenceSettings& settings, double crane_height_m,
                                  double t, const ShipState& ship);
// The same with SinCos(ship.roll) and SinCos(ship.pitch) given (e.g. the plant model's).
ReferenceSample EvaluateReference(const ReferenceSettings& settings, double crane_height_m,
                                  double t, const ShipState& ship, const SinCosPair& roll,
                                  const SinCosPair& pitch);

}  // namespace cranebench
