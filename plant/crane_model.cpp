#include "plant/crane_model.hpp"

#include <cmath>

#include "core/sincos.hpp"

namespace cranebench {
namespace {

// The ship rotation R = R_y(ψ) R_x(φ) of (2) and its angle derivatives, applied to vectors rather
// than built as matrices: the model needs R, Ṙ, R̈ only applied to the trolley's crane-frame point
// and velocity, and the first two columns of R. With c = cos, s = sin of the axis angle,
//   R_x v = (v₀, c v₁ − s v₂, s v₁ + c v₂),   R_x' v = (0, −s v₁ − c v₂, c v₁ − s v₂),
//   R_x'' v = (0, −c v₁ + s v₂, −s v₁ − c v₂),
//   R_y v = (c v₀ + s v₂, v₁, −s v₀ + c v₂),  R_y' v = (−s v₀ + c v₂, 0, −c v₀ − s v₂),
//   R_y'' v = (−c v₀ − s v₂, 0, s v₀ − c v₂),
// where ' is d/dangle. A 3×3 product is 27 multiplications; each of these is at most 4.
struct AxisTrig {
  double c, s;
};

Vec3 RotX(const AxisTrig& a, const Vec3& v) {
  return {v[0], a.c * v[1] - a.s * v[2], a.s * v[1] + a.c * v[2]};
}
Vec3 RotXd(const AxisTrig& a, const Vec3& v) {
  return {0.0, -a.s * v[1] - a.c * v[2], a.c * v[1] - a.s * v[2]};
}
Vec3 RotXdd(const AxisTrig& a, const Vec3& v) {
  return {0.0, -a.c * v[1] + a.s * v[2], -a.s * v[1] - a.c * v[2]};
}
Vec3 RotY(const AxisTrig& a, const Vec3& v) {
  return {a.c * v[0] + a.s * v[2], v[1], -a.s * v[0] + a.c * v[2]};
}
Vec3 RotYd(const AxisTrig& a, const Vec3& v) {
  return {-a.s * v[0] + a.c * v[2], 0.0, -a.c * v[0] - a.s * v[2]};
}
Vec3 RotYdd(const AxisTrig& a, const Vec3& v) {
  return {-a.c * v[0] - a.s * v[2], 0.0, a.s * v[0] - a.c * v[2]};
}

AxisTrig Trig(double angle) {
  const SinCosPair p = SinCos(angle);
  return {p.cos, p.sin};
}

AxisTrig Trig(const SinCosPair& p) {
  return {p.cos, p.sin};
}

}  // namespace

CraneAngles ComputeCraneAngles(const Vec4& q, const ShipState& ship) {
  return {SinCos(ship.roll), SinCos(ship.pitch), SinCos(q[kDelta]), SinCos(q[kTheta])};
}

void ComputeCraneModel(const CraneParameters& p, const Vec4& q, const Vec4& qd,
                       const ShipState& ship, CraneModel* out) {
  ComputeCraneModel(p, q, qd, ship, ComputeCraneAngles(q, ship), out);
}

Mat3 ShipRotation(double roll, double pitch) {
  const AxisTrig rx = Trig(roll), ry = Trig(pitch);
  Mat3 out;
  for (int j = 0; j < 3; ++j) out.col(j) = RotY(ry, RotX(rx, Vec3::Unit(j)));
  return out;
}

void ComputeCraneModel(const CraneParameters& p, const Vec4& q, const Vec4& qd,
                       const ShipState& ship, const CraneAngles& angles, CraneModel* out) {
  out->angles = angles;
  const AxisTrig rx = Trig(angles.roll), ry = Trig(angles.pitch);
  const double roll_rate = ship.roll_rate, pitch_rate = ship.pitch_rate;

  // The trolley in the crane frame: c = [x, y, h], ċ = [ẋ, ẏ, 0].
  const Vec3 crane_point(q[kX], q[kY], p.crane_height_m);
  const Vec3 crane_velocity(qd[kX], qd[kY], 0.0);

  // R c, Ṙ c, R̈ c and Ṙ ċ with R = R_y(ψ) R_x(φ):
  //   Ṙ = ψ̇ R_y' R_x + φ̇ R_y R_x',
  //   R̈ = ψ̇² R_y'' R_x + ψ̈ R_y' R_x + 2ψ̇φ̇ R_y' R_x' + φ̇² R_y R_x'' + φ̈ R_y R_x'.
  const Vec3 xc = RotX(rx, crane_point), xdc = RotXd(rx, crane_point);
  const Vec3 rc = RotY(ry, xc);
  const Vec3 rd_c = pitch_rate * RotYd(ry, xc) + roll_rate * RotY(ry, xdc);
  const Vec3 rdd_c = (pitch_rate * pitch_rate) * RotYdd(ry, xc) + ship.pitch_acc * RotYd(ry, xc) +
                     (2.0 * pitch_rate * roll_rate) * RotYd(ry, xdc) +
                     (roll_rate * roll_rate) * RotY(ry, RotXdd(rx, crane_point)) +
                     ship.roll_acc * RotY(ry, xdc);
  const Vec3 xv = RotX(rx, crane_velocity);
  const Vec3 rd_v = pitch_rate * RotYd(ry, xv) + roll_rate * RotY(ry, RotXd(rx, crane_velocity));
  // The rails' directions R e_1, R e_2 (the first two columns of R).
  const Vec3 rail_x(ry.c, 0.0, -ry.s);
  const Vec3 rail_y(ry.s * rx.s, rx.c, ry.c * rx.s);

  // Trolley: p_t = R c + z e_Z, ṗ_t = R ċ + Ṙ c + ż e_Z, a_t⁰ = 2 Ṙ ċ + R̈ c + z̈ e_Z.
  out->trolley_position = rc;
  out->trolley_position.z() += ship.heave;
  out->trolley_velocity = qd[kX] * rail_x + qd[kY] * rail_y + rd_c;
  out->trolley_velocity.z() += ship.heave_rate;
  Vec3 trolley_acc0 = 2.0 * rd_v + rdd_c;
  trolley_acc0.z() += ship.heave_acc;

  // Rope direction r(δ,θ) and its partial derivatives.
  const AxisTrig delta = Trig(angles.delta), theta = Trig(angles.theta);
  const double sd = delta.s, cd = delta.c;
  const double st = theta.s, ct = theta.c;
  const Vec3 r(-ct * sd, st, -ct * cd);
  const Vec3 r_d(-ct * cd, 0.0, ct * sd);   // ∂r/∂δ
  const Vec3 r_t(st * sd, ct, st * cd);     // ∂r/∂θ
  const Vec3 r_dd(ct * sd, 0.0, ct * cd);   // ∂²r/∂δ²
  const Vec3 r_dt(st * cd, 0.0, -st * sd);  // ∂²r/∂δ∂θ
  const Vec3 r_tt(ct * sd, -st, ct * cd);   // ∂²r/∂θ²

  const double l = p.rope_length_m;
  const double dd = qd[kDelta], dt = qd[kTheta];
  out->payload_position = out->trolley_position + l * r;
  out->payload_velocity = out->trolley_velocity + l * (r_d * dd + r_t * dt);
  const Vec3 payload_acc0 =
      trolley_acc0 + l * (r_dd * (dd * dd) + 2.0 * r_dt * (dd * dt) + r_tt * (dt * dt));

  // Jacobians: J_t = [R e_1, R e_2, 0, 0], J_l = [R e_1, R e_2, l ∂r/∂δ, l ∂r/∂θ].
  Mat34& jl = out->payload_jacobian;
  jl.col(kX) = rail_x;
  jl.col(kY) = rail_y;
  jl.col(kDelta) = l * r_d;
  jl.col(kTheta) = l * r_t;

  // M = m_t J_tᵀJ_t + m_p J_lᵀJ_l, written out with the structure of the Gram matrix: the rail
  // directions are orthonormal (the upper-left block is (m_t + m_p) I), |∂r/∂δ|² = cos²θ,
  // |∂r/∂θ|² = 1 and ∂r/∂δ · ∂r/∂θ = 0 (the lower-right block is m_p l² diag(cos²θ, 1)).
  const double mt = p.trolley_mass_kg, mp = p.payload_mass_kg, g = p.gravity_mps2;
  const double mpl = mp * l;
  Mat4& m = out->mass;
  m(kX, kX) = m(kY, kY) = mt + mp;
  m(kX, kY) = m(kY, kX) = 0.0;
  m(kX, kDelta) = m(kDelta, kX) = mpl * rail_x.dot(r_d);
  m(kX, kTheta) = m(kTheta, kX) = mpl * rail_x.dot(r_t);
  m(kY, kDelta) = m(kDelta, kY) = mpl * rail_y.dot(r_d);
  m(kY, kTheta) = m(kTheta, kY) = mpl * rail_y.dot(r_t);
  m(kDelta, kDelta) = mpl * l * (ct * ct);
  m(kTheta, kTheta) = mpl * l;
  m(kDelta, kTheta) = m(kTheta, kDelta) = 0.0;

  // n = J_lᵀ m_p (a_l⁰ + g e_Z) + J_tᵀ m_t (a_t⁰ + g e_Z).
  Vec3 payload_load = mp * payload_acc0;
  payload_load.z() += mp * g;
  Vec3 trolley_load = mt * trolley_acc0;
  trolley_load.z() += mt * g;
  const Vec3 rail_load = payload_load + trolley_load;
  Vec4& n = out->bias;
  n[kX] = rail_x.dot(rail_load);
  n[kY] = rail_y.dot(rail_load);
  n[kDelta] = l * r_d.dot(payload_load);
  n[kTheta] = l * r_t.dot(payload_load);

  // Rig effects (docs: rig effects), zero by default: friction on the rails, viscous swing
  // damping. Skipped when zero, which changes no bit (the terms would add ±0) and saves a tanh.
  if (p.trolley_viscous_friction_Nspm != 0.0 || p.trolley_coulomb_friction_N != 0.0) {
    for (int axis : {kX, kY}) {
      const double v = qd[axis];
      n[axis] += p.trolley_viscous_friction_Nspm * v +
                 p.trolley_coulomb_friction_N * std::tanh(v / p.coulomb_smoothing_mps);
    }
  }
  if (p.swing_damping_Nmsprad != 0.0) {
    n[kDelta] += p.swing_damping_Nmsprad * dd;
    n[kTheta] += p.swing_damping_Nmsprad * dt;
  }
}

CraneEnergy ComputeEnergy(const CraneParameters& p, const CraneModel& model) {
  CraneEnergy e;
  e.kinetic = 0.5 * p.trolley_mass_kg * model.trolley_velocity.squaredNorm() +
              0.5 * p.payload_mass_kg * model.payload_velocity.squaredNorm();
  e.potential = p.gravity_mps2 * (p.trolley_mass_kg * model.trolley_position.z() +
                                  p.payload_mass_kg * model.payload_position.z());
  return e;
}

}  // namespace cranebench
