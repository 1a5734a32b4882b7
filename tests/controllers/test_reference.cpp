// The reference trajectory of docs/design.md#reference: the exact mapping inverts (2), and the chain-rule
// derivatives agree with finite differences along the moving ship.
#include <gtest/gtest.h>

#include <cmath>

#include "controllers/reference.hpp"
#include "plant/crane_model.hpp"
#include "plant/ship_motion.hpp"

namespace cranebench {
namespace {

constexpr double kHeight = 0.9;

TEST(Reference, ExactMappingInvertsTheTrolleyKinematics) {
  const ShipMotion ship = ShipMotion::SeaState3();
  const ReferenceSettings s;  // circle (35), exact
  for (double t = 0.0; t < 60.0; t += 0.37) {
    const ShipState st = ship.Sample(t);
    const ReferenceSample r = EvaluateReference(s, kHeight, t, st);
    // p_t of (2) at (x_d, y_d) must hit (X_d, Y_d).
    const Vec3 pt = ShipRotation(st.roll, st.pitch) * Vec3(r.position[0], r.position[1], kHeight);
    EXPECT_NEAR(pt.x(), r.inertial[0], 1e-14);
    EXPECT_NEAR(pt.y(), r.inertial[1], 1e-14);
    EXPECT_NEAR(r.inertial[0], 0.3 + 0.12 * std::sin(0.07 * t), 1e-15);  // (35)
    EXPECT_NEAR(r.inertial[1], 0.3 + 0.12 * std::cos(0.07 * t), 1e-15);
  }
}

TEST(Reference, PaperEq12DiffersByUsingYdForyd) {
  const ShipMotion ship = ShipMotion::SeaState3();
  ReferenceSettings exact, paper;
  paper.mapping = ReferenceMapping::kPaperEq12;
  const ShipState st = ship.Sample(3.0);
  const ReferenceSample a = EvaluateReference(exact, kHeight, 3.0, st);
  const ReferenceSample b = EvaluateReference(paper, kHeight, 3.0, st);
  EXPECT_EQ(a.position[1], b.position[1]);
  const double expected_x =
      (a.inertial[0] - a.inertial[1] * std::sin(st.pitch) * std::sin(st.roll) -
       kHeight * std::sin(st.pitch) * std::cos(st.roll)) /
      std::cos(st.pitch);
  EXPECT_NEAR(b.position[0], expected_x, 1e-15);
  EXPECT_GT(std::abs(a.position[0] - b.position[0]), 1e-6);
}

TEST(Reference, ChainRuleDerivativesMatchFiniteDifferences) {
  const ShipMotion ship = ShipMotion::SeaState3();
  for (ReferenceKind kind :
       {ReferenceKind::kCircle, ReferenceKind::kConstant, ReferenceKind::kMove}) {
    ReferenceSettings s;
    s.kind = kind;
    s.move_to_m = Vec2(0.5, 0.1);
    s.move_start_s = 1.0;
    s.move_duration_s = 8.0;
    for (double t = 1.3; t < 9.0; t += 0.71) {
      const double h = 1e-4;
      auto at = [&](double tt) { return EvaluateReference(s, kHeight, tt, ship.Sample(tt)); };
      const ReferenceSample r = at(t), rp = at(t + h), rm = at(t - h);
      // Central differences: error h²/6 |x⃛| ≈ 2e-9 × O(1): 1e-7 tolerance.
      EXPECT_LE((r.velocity - (rp.position - rm.position) / (2 * h)).cwiseAbs().maxCoeff(), 1e-7)
          << "kind " << int(kind) << " t " << t;
      EXPECT_LE((r.acceleration - (rp.velocity - rm.velocity) / (2 * h)).cwiseAbs().maxCoeff(),
                1e-6)
          << "kind " << int(kind) << " t " << t;
    }
  }
}

TEST(Reference, MoveIsMinimumJerkBetweenItsEnds) {
  ReferenceSettings s;
  s.kind = ReferenceKind::kMove;
  s.center_m = Vec2(0.1, 0.2);
  s.move_to_m = Vec2(0.5, 0.4);
  s.move_start_s = 2.0;
  s.move_duration_s = 4.0;
  const ShipState still;
  EXPECT_EQ(EvaluateReference(s, kHeight, 0.0, still).inertial, Vec2(0.1, 0.2));
  EXPECT_NEAR((EvaluateReference(s, kHeight, 4.0, still).inertial - Vec2(0.3, 0.3)).norm(), 0,
              1e-15);
  EXPECT_NEAR((EvaluateReference(s, kHeight, 6.0, still).inertial - Vec2(0.5, 0.4)).norm(), 0,
              1e-15);
  EXPECT_EQ(EvaluateReference(s, kHeight, 9.0, still).velocity, Vec2::Zero());
}

}  // namespace
}  // namespace cranebench
