// The crane's equations of motion, derived (not transcribed) from the kinematics (2)–(3).
//
//   p_t = R(φ,ψ) [x, y, h]ᵀ + z e_Z,   R = R_y(ψ) R_x(φ)                                  (2)
//   p_l = p_t + l r(δ,θ),               r = [−cosθ sinδ, sinθ, −cosθ cosδ]ᵀ                 (3)
//
// With J_i = ∂p_i/∂q and a_i⁰ the acceleration of mass i at q̈ = 0 (ship motion included),
// Lagrange's equations for T = ½ Σ m_i |ṗ_i|², V = g Σ m_i Z_i become (docs/design.md#plant)
//
//   M(q,t) q̈ + n(q,q̇,t) = [u_x, u_y, 0, 0]ᵀ + Q_d,
//   M = Σ m_i J_iᵀ J_i,   n = Σ m_i J_iᵀ (a_i⁰ + g e_Z) + friction + swing damping.
//
// This one function serves the plant (true parameters) and every controller (nominal parameters).
// The printed coefficients of (4) are garbled and partly wrong (m13, the row-y gravity and ψ̈
// terms); tests/plant/test_crane_model.cpp documents the errata against this derivation.
#pragma once

#include "core/sincos.hpp"
#include "core/types.hpp"
#include "plant/crane_parameters.hpp"

namespace cranebench {

// The sines and cosines the model needs: ship roll φ and pitch ψ, swing δ and θ.
struct CraneAngles {
  SinCosPair roll, pitch, delta, theta;
};
CraneAngles ComputeCraneAngles(const Vec4& q, const ShipState& ship);

struct CraneModel {
  Mat4 mass;               // M(q,t), symmetric positive definite
  Vec4 bias;               // n(q,q̇,t)
  Mat34 payload_jacobian;  // J_l = ∂p_l/∂q, maps inertial payload forces to Q = J_lᵀF
  Vec3 trolley_position;   // p_t, inertial frame [m]
  Vec3 payload_position;   // p_l, inertial frame [m]
  Vec3 trolley_velocity;   // ṗ_t [m/s]
  Vec3 payload_velocity;   // ṗ_l [m/s]
  CraneAngles angles;      // of (q, ship): whoever needs them at the same angles reuses them
};

// Fills every field of *out. No allocation; safe to call from any thread.
void ComputeCraneModel(const CraneParameters& params, const Vec4& q, const Vec4& qd,
                       const ShipState& ship, CraneModel* out);
// The same with the angles' sines and cosines given: `angles` must be ComputeCraneAngles(q, ship)
// (the same values bit for bit, e.g. another model's at the same q and ship angles).
void ComputeCraneModel(const CraneParameters& params, const Vec4& q, const Vec4& qd,
                       const ShipState& ship, const CraneAngles& angles, CraneModel* out);

// A symmetric positive definite 2×2 matrix factored as L diag(d1, d2) Lᵀ, L = [1 0; l 1], kept
// as l and the reciprocals 1/d1, 1/d2 (two divisions per factorization, none per solve). Its
// solves never form a product of two entries of the matrix, so they stay exact to rounding where
// the closed-form inverse's determinant would underflow (a 1e-300 kg payload: entries ~1e-301).
struct Ldlt2 {
  double inv_d1 = 1.0, l = 0.0, inv_d2 = 1.0;
  static Ldlt2 Factor(const Mat2& m);
  Vec2 Solve(const Vec2& v) const;
  Mat2 Solve(const Mat2& m) const;  // column by column
};

// The inverse of a symmetric positive definite M = [A B; Bᵀ D] (2×2 blocks: trolley, swing) by
// the Schur complement S = D − Bᵀ A⁻¹ B of A, the block formulas (8)–(9) of the paper:
//   M⁻¹ = [A⁻¹ + A⁻¹B S⁻¹ BᵀA⁻¹, −A⁻¹B S⁻¹; −S⁻¹BᵀA⁻¹, S⁻¹],  S⁻¹ = M̄22 of (9).
struct BlockInverse {
  Ldlt2 a;       // A
  Mat2 a_inv_b;  // A⁻¹ B
  Ldlt2 s;       // S
};
BlockInverse InvertByBlocks(const Mat4& mass);
// x = M⁻¹ rhs from the blocks: elimination of the trolley block, the 2×2 Schur system, back
// substitution. No allocation.
Vec4 SolveByBlocks(const BlockInverse& inverse, const Vec4& rhs);

// q̈ = M⁻¹ (Q − n) for generalized forces Q (input + disturbances), by the block solve above.
Vec4 SolveAcceleration(const CraneModel& model, const Vec4& generalized_force);

// The small solves are inline: the plant's RHS and the laws' decoupling call them per stage.
inline Ldlt2 Ldlt2::Factor(const Mat2& m) {
  Ldlt2 f;
  f.inv_d1 = 1.0 / m(0, 0);
  f.l = m(1, 0) * f.inv_d1;
  // The crane's trolley block is (m_t + m_p) I: then l·m10 is ±0, d2 = m11 exactly, and the
  // second division would repeat the first.
  f.inv_d2 = m(1, 0) == 0.0 && m(1, 1) == m(0, 0) ? f.inv_d1 : 1.0 / (m(1, 1) - f.l * m(1, 0));
  return f;
}

inline Vec2 Ldlt2::Solve(const Vec2& v) const {
  const double x2 = (v[1] - l * v[0]) * inv_d2;
  return {v[0] * inv_d1 - l * x2, x2};
}

inline Mat2 Ldlt2::Solve(const Mat2& m) const {
  Mat2 out;
  out.col(0) = Solve(Vec2(m.col(0)));
  out.col(1) = Solve(Vec2(m.col(1)));
  return out;
}

inline BlockInverse InvertByBlocks(const Mat4& mass) {
  // M = [A B; Bᵀ D] with A, D 2×2: S = D − Bᵀ A⁻¹ B (the Schur complement of A). For the crane
  // A = (m_t + m_p) I, so this costs a few dozen flops against a 4×4 inverse.
  const Mat2 a = mass.block<2, 2>(0, 0), b = mass.block<2, 2>(0, 2), d = mass.block<2, 2>(2, 2);
  BlockInverse out;
  out.a = Ldlt2::Factor(a);
  out.a_inv_b = out.a.Solve(b);
  out.s = Ldlt2::Factor(d - b.transpose() * out.a_inv_b);
  return out;
}

inline Vec4 SolveByBlocks(const BlockInverse& inv, const Vec4& rhs) {
  // Elimination of the trolley block, the 2×2 Schur system, back substitution:
  //   x_u = S⁻¹ (f_u − (A⁻¹B)ᵀ f_a),  x_a = A⁻¹ f_a − A⁻¹B x_u.
  const Vec2 fa = rhs.head<2>();
  const Vec2 xu = inv.s.Solve(Vec2(rhs.tail<2>() - inv.a_inv_b.transpose() * fa));
  Vec4 x;
  x.head<2>() = inv.a.Solve(fa) - inv.a_inv_b * xu;
  x.tail<2>() = xu;
  return x;
}

inline Vec4 SolveAcceleration(const CraneModel& model, const Vec4& generalized_force) {
  return SolveByBlocks(InvertByBlocks(model.mass), generalized_force - model.bias);
}

// Kinetic energy T and potential energy V = g Σ m_i Z_i (ship frame origin at Z = 0).
struct CraneEnergy {
  double kinetic = 0.0;
  double potential = 0.0;
  double total() const { return kinetic + potential; }
};
CraneEnergy ComputeEnergy(const CraneParameters& params, const CraneModel& model);

// R = R_y(ψ) R_x(φ): crane (= ship) frame to inertial frame, as in (2).
Mat3 ShipRotation(double roll, double pitch);

}  // namespace cranebench
