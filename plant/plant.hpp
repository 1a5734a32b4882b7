// The simulated plant: true crane parameters, prescribed ship motion and disturbances.
// State y = [q; q̇] ∈ R⁸; input u = [u_x, u_y] held by the caller.
//
//   ẏ = [q̇; M⁻¹(q,t) ([u; 0; 0] + Δ(t) + J_lᵀ(q,t) F(t) − n(q,q̇,t))]
//
// Immutable after construction, so one Plant can serve any number of integrators.
#pragma once

#include <vector>

#include "core/types.hpp"
#include "plant/crane_model.hpp"
#include "plant/crane_parameters.hpp"
#include "plant/disturbances.hpp"
#include "plant/ship_motion.hpp"

namespace cranebench {

using Vec8 = Eigen::Matrix<double, 8, 1>;

class Plant {
 public:
  Plant(CraneParameters params, ShipMotion ship, Disturbances disturbances);

  Vec8 Derivative(double t, const Vec8& y, const Vec2& u) const;

  // What the dynamics at (t, y) need besides the input and the disturbances: the ship sample and
  // the model (M, n, J_l, kinematics). An integrator keeps the one at the end of its step, where
  // the next sample observes the plant and the next step starts, so neither recomputes it.
  struct Evaluation {
    double t = 0.0;
    ShipState ship;
    CraneModel model;
  };
  void Evaluate(double t, const Vec8& y, Evaluation* out) const;
  // The same with the ship already sampled at t (several stages at one time share a sample).
  void Evaluate(double t, const ShipState& ship, const Vec8& y, Evaluation* out) const;
  // ẏ = [q̇; M⁻¹(Q_d + [u; 0; 0] − n)] from an evaluation at (e.t, y): one block solve. `side`
  // picks the pulse value exactly at a pulse edge (disturbances.hpp).
  Vec8 Derivative(const Evaluation& e, const Vec8& y, const Vec2& u,
                  PulseSide side = PulseSide::kRight) const;

  // Everything the recorder wants to know at (t, y): model, disturbance force, ship.
  struct Snapshot {
    ShipState ship;
    CraneModel model;
    Vec3 payload_force;  // F(t), inertial
    Vec4 generalized;    // Q_d(t) = Δ + J_lᵀ F
  };
  Snapshot Observe(double t, const Vec8& y) const;
  Snapshot Observe(const Evaluation& e) const;  // from an evaluation at (e.t, y)

  const CraneParameters& params() const { return params_; }
  const ShipMotion& ship() const { return ship_; }
  const Disturbances& disturbances() const { return disturbances_; }
  const std::vector<double>& breakpoints() const { return breakpoints_; }

 private:
  CraneParameters params_;
  ShipMotion ship_;
  Disturbances disturbances_;
  DisturbanceIndex disturbance_index_;  // what Derivative and Observe evaluate
  std::vector<double> breakpoints_;
};

}  // namespace cranebench
