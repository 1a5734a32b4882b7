#include "controllers/sliding_mode.hpp"

#include <Eigen/LU>

namespace cranebench {

DecoupledModel Decouple(const CraneModel& model) {
  // The Schur complement of the trolley block (plant/crane_model.hpp, InvertByBlocks): the
  // blocks of M⁻¹ that (5)–(10) need, b_u = M̄21 = −S⁻¹(A⁻¹B)ᵀ and b_a = M̄11 = A⁻¹ − A⁻¹B M̄21,
  // and η = −M⁻¹n by the block solve; no 4×4 inverse.
  const BlockInverse inv = InvertByBlocks(model.mass);
  const Vec4 eta = -SolveByBlocks(inv, model.bias);
  DecoupledModel out;
  out.eta_a = eta.head<2>();
  out.eta_u = eta.tail<2>();
  out.b_u = -inv.s.Solve(Mat2(inv.a_inv_b.transpose()));
  out.b_a = inv.a.Solve(Mat2(Mat2::Identity())) - inv.a_inv_b * out.b_u;
  return out;
}

DecoupledModel DecoupleByBlocks(const CraneModel& model) {
  const Mat2 m11 = model.mass.block<2, 2>(0, 0), m12 = model.mass.block<2, 2>(0, 2);
  const Mat2 m21 = model.mass.block<2, 2>(2, 0), m22 = model.mass.block<2, 2>(2, 2);
  const Vec2 n_a = model.bias.head<2>(), n_u = model.bias.tail<2>();
  // (8): M̄11 = (M11 − M12 M22⁻¹ M21)⁻¹,  M̄12 = −M̄11 M12 M22⁻¹
  const Mat2 mbar11 = (m11 - m12 * m22.inverse() * m21).inverse();
  const Mat2 mbar12 = -mbar11 * m12 * m22.inverse();
  // (9): M̄22 = (M22 − M21 M11⁻¹ M12)⁻¹,  M̄21 = −M̄22 M21 M11⁻¹
  const Mat2 mbar22 = (m22 - m21 * m11.inverse() * m12).inverse();
  const Mat2 mbar21 = -mbar22 * m21 * m11.inverse();
  DecoupledModel out;
  // (10): η_a = −M̄11 N_a − M̄12 N_u, η_u = −M̄21 N_a − M̄22 N_u, b_a = M̄11, b_u = M̄21
  out.eta_a = -mbar11 * n_a - mbar12 * n_u;
  out.eta_u = -mbar21 * n_a - mbar22 * n_u;
  out.b_a = mbar11;
  out.b_u = mbar21;
  return out;
}

SlidingTerms ComputeSlidingTerms(const DecoupledModel& model, const SlidingSurface& s,
                                 const Measurement& m, const ReferenceSample& ref,
                                 bool include_reference_acceleration) {
  SlidingTerms out;
  const Vec2 e_u = m.q.tail<2>();
  const Vec2 ed_u = m.qd.tail<2>();
  out.e_a = m.q.head<2>() - ref.position;
  out.ed_a = m.qd.head<2>() - ref.velocity;
  // (13)
  out.sigma = out.ed_a + s.lambda1.cwiseProduct(out.e_a) + s.lambda2.cwiseProduct(ed_u) +
              s.lambda3.cwiseProduct(e_u);
  // (16)
  out.psi = model.eta_a + s.lambda1.cwiseProduct(out.ed_a) + s.lambda2.cwiseProduct(model.eta_u) +
            s.lambda3.cwiseProduct(ed_u);
  if (include_reference_acceleration) out.psi -= ref.acceleration;
  out.gamma = model.b_a + s.lambda2.asDiagonal() * model.b_u;
  return out;
}

}  // namespace cranebench
