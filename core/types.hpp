// Value types shared by every layer: fixed-size Eigen vectors for the hot path and the ship-motion
// sample. No heap, no behaviour beyond plain data.
#pragma once

#include <Eigen/Core>

namespace cranebench {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
using Vec4 = Eigen::Matrix<double, 4, 1>;
using Mat2 = Eigen::Matrix2d;
using Mat3 = Eigen::Matrix3d;
using Mat4 = Eigen::Matrix4d;
using Mat34 = Eigen::Matrix<double, 3, 4>;

// Generalized coordinates q = [x, y, δ, θ] (docs/design.md#coordinates): trolley x, y in the crane frame [m], swing
// angles δ about X_o and θ about Y_o in the inertial frame [rad].
enum Coordinate : int { kX = 0, kY = 1, kDelta = 2, kTheta = 3 };

// Ship motion at one instant: roll φ, pitch ψ [rad], heave z [m] with first and second time
// derivatives. Prescribed, never integrated.
struct ShipState {
  double roll = 0.0, roll_rate = 0.0, roll_acc = 0.0;
  double pitch = 0.0, pitch_rate = 0.0, pitch_acc = 0.0;
  double heave = 0.0, heave_rate = 0.0, heave_acc = 0.0;
};

}  // namespace cranebench
