// The sliding-mode core shared by the three laws, evaluated with the controller's NOMINAL
// parameters and the measured ship motion (docs/design.md#controllers).
//
// Decoupled model (5)–(10): with M q̈ + n = [u_a; 0] the accelerations are
//   q̈ = −M⁻¹ n + M⁻¹[:, 0:2] u_a  =  [η_a; η_u] + [b_a; b_u] u_a,
// which equals the block (Schur-complement) formulas M̄11, M̄12, M̄21, M̄22 of (8)–(9).
//
// Sliding surface (13):  σ = ė_a + λ1 e_a + λ2 ė_u + λ3 e_u,  e_a = q_a − q_a,d,  e_u = [δ, θ]
// σ-dynamics (16):       σ̇ = Ψ + Γ u_a  (nominal, Ψ̃ = 0)
//   Ψ = η_a − q̈_a,d + λ1 ė_a + λ2 η_u + λ3 ė_u   (the paper's (11) drops q̈_a,d: optional)
//   Γ = b_a + λ2 b_u
// λ1, λ2, λ3 are diagonal (13): stored as their diagonals.
#pragma once

#include "controllers/reference.hpp"
#include "core/types.hpp"
#include "plant/crane_model.hpp"

namespace cranebench {

struct DecoupledModel {
  Vec2 eta_a, eta_u;  // η_a, η_u [m/s², rad/s²]
  Mat2 b_a, b_u;      // b_a = M̄11, b_u = M̄21
};

// By the Schur complement of the trolley block (what the controllers use; a few dozen flops).
DecoupledModel Decouple(const CraneModel& model);
// From the block formulas (8)–(9) of the paper as printed (four 2×2 inverses); for the
// equivalence test.
DecoupledModel DecoupleByBlocks(const CraneModel& model);

struct SlidingSurface {
  Vec2 lambda1 = Vec2(220.0, 150.0);  // λ11, λ12 (37)
  Vec2 lambda2 = Vec2(1e-4, -1e-4);   // λ21, λ22 (37)
  Vec2 lambda3 = Vec2(21.0, -16.0);   // λ31, λ32 (37)
};

// What the controller measures at a sample instant.
struct Measurement {
  double t = 0.0;
  Vec4 q = Vec4::Zero();
  Vec4 qd = Vec4::Zero();
  ShipState ship;
};

struct SlidingTerms {
  Vec2 e_a, ed_a;  // tracking error and its rate
  Vec2 sigma;      // σ (13)
  Vec2 psi;        // Ψ (16)
  Mat2 gamma;      // Γ (16)
};

SlidingTerms ComputeSlidingTerms(const DecoupledModel& model, const SlidingSurface& surface,
                                 const Measurement& m, const ReferenceSample& ref,
                                 bool include_reference_acceleration);

}  // namespace cranebench
