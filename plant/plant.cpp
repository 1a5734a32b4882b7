#include "plant/plant.hpp"

namespace cranebench {

Plant::Plant(CraneParameters params, ShipMotion ship, Disturbances disturbances)
    : params_(params),
      ship_(std::move(ship)),
      disturbances_(std::move(disturbances)),
      breakpoints_(disturbances_.Breakpoints()) {
  params_.Validate();
  disturbances_.Validate();
  disturbance_index_ = DisturbanceIndex(disturbances_);
}

void Plant::Evaluate(double t, const ShipState& ship, const Vec8& y, Evaluation* out) const {
  out->t = t;
  out->ship = ship;
  ComputeCraneModel(params_, y.head<4>(), y.tail<4>(), ship, &out->model);
}

void Plant::Evaluate(double t, const Vec8& y, Evaluation* out) const {
  Evaluate(t, ship_.Sample(t), y, out);
}

Vec8 Plant::Derivative(const Evaluation& e, const Vec8& y, const Vec2& u, PulseSide side) const {
  Vec4 force = disturbance_index_.Total(e.t, e.model.payload_jacobian, side);
  force[kX] += u[0];
  force[kY] += u[1];
  Vec8 out;
  out.head<4>() = y.tail<4>();
  out.tail<4>() = SolveAcceleration(e.model, force);
  return out;
}

Vec8 Plant::Derivative(double t, const Vec8& y, const Vec2& u) const {
  Evaluation e;
  Evaluate(t, y, &e);
  return Derivative(e, y, u);
}

Plant::Snapshot Plant::Observe(const Evaluation& e) const {
  Snapshot s;
  s.ship = e.ship;
  s.model = e.model;
  s.payload_force = disturbance_index_.PayloadForce(e.t);
  s.generalized = disturbance_index_.Total(e.t, e.model.payload_jacobian);
  return s;
}

Plant::Snapshot Plant::Observe(double t, const Vec8& y) const {
  Evaluation e;
  Evaluate(t, y, &e);
  return Observe(e);
}

}  // namespace cranebench
