// The sliding-mode core and the control laws against their equations (docs/design.md#controllers).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>

#include "controllers/controller.hpp"
#include "core/error.hpp"
#include "plant/ship_motion.hpp"
#include "sim/closed_loop.hpp"

namespace cranebench {
namespace {

Measurement RandomMeasurement(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Measurement m;
  m.t = 3.0 + u(rng);
  m.q << 0.3 + 0.2 * u(rng), 0.2 * u(rng), 0.6 * u(rng), 0.6 * u(rng);
  m.qd << 0.3 * u(rng), 0.3 * u(rng), u(rng), u(rng);
  m.ship = ShipState{0.1 * u(rng), 0.1 * u(rng),  0.3 * u(rng), 0.1 * u(rng), 0.1 * u(rng),
                     0.3 * u(rng), 0.05 * u(rng), 0.1 * u(rng), 0.5 * u(rng)};
  return m;
}

TEST(Decoupling, BlockFormulasOfEq8And9EqualTheBlocksOfMInverse) {
  std::mt19937_64 rng(11);
  const CraneParameters p;
  for (int i = 0; i < 500; ++i) {
    const Measurement m = RandomMeasurement(rng);
    CraneModel model;
    ComputeCraneModel(p, m.q, m.qd, m.ship, &model);
    const DecoupledModel a = Decouple(model);
    const DecoupledModel b = DecoupleByBlocks(model);
    // Two exact formulas for the same 2×2 blocks; the entries are O(1–100), cond(M) ≲ 1e3:
    // agreement to 1e-10 absolute is rounding plus a wide margin.
    EXPECT_LE((a.b_a - b.b_a).cwiseAbs().maxCoeff(), 1e-10);
    EXPECT_LE((a.b_u - b.b_u).cwiseAbs().maxCoeff(), 1e-10);
    EXPECT_LE((a.eta_a - b.eta_a).cwiseAbs().maxCoeff(), 1e-10);
    EXPECT_LE((a.eta_u - b.eta_u).cwiseAbs().maxCoeff(), 1e-10);
    // (8)–(9) also state M̄21 = M̄12ᵀ... only when M̄ is symmetric, which it is: b_u = M̄21 must
    // equal the transpose of the upper-right block of M⁻¹.
    const Mat4 inv = model.mass.inverse();
    EXPECT_LE((b.b_u - inv.block<2, 2>(0, 2).transpose()).cwiseAbs().maxCoeff(), 1e-10);
    // Both against the general 4×4 inverse (cofactor expansion), independent of the blocks.
    const Vec4 eta = -inv * model.bias;
    EXPECT_LE((a.b_a - inv.block<2, 2>(0, 0)).cwiseAbs().maxCoeff(), 1e-10);
    EXPECT_LE((a.b_u - inv.block<2, 2>(2, 0)).cwiseAbs().maxCoeff(), 1e-10);
    EXPECT_LE((a.eta_a - eta.head<2>()).cwiseAbs().maxCoeff(), 1e-10);
    EXPECT_LE((a.eta_u - eta.tail<2>()).cwiseAbs().maxCoeff(), 1e-10);
    // And q̈ = η + b u solves the model for any input.
    const Vec2 u(13.0, -7.0);
    Vec4 force = Vec4::Zero();
    force.head<2>() = u;
    const Vec4 qdd = SolveAcceleration(model, force);
    EXPECT_LE((qdd.head<2>() - (a.eta_a + a.b_a * u)).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LE((qdd.tail<2>() - (a.eta_u + a.b_u * u)).cwiseAbs().maxCoeff(), 1e-9);
  }
}

// Independent evaluation of σ, Ψ, Γ from their definitions (13), (16), written out per axis.
struct HandTerms {
  Vec2 sigma, psi;
  Mat2 gamma;
};
HandTerms ByHand(const ControllerGains& g, const Measurement& m, const ReferenceSample& r) {
  CraneModel model;
  ComputeCraneModel(g.nominal, m.q, m.qd, m.ship, &model);
  const Mat4 inv = model.mass.inverse();
  const Vec4 eta = -inv * model.bias;
  HandTerms h;
  for (int i = 0; i < 2; ++i) {
    const double l1 = g.surface.lambda1[i], l2 = g.surface.lambda2[i], l3 = g.surface.lambda3[i];
    const double e = m.q[i] - r.position[i], ed = m.qd[i] - r.velocity[i];
    h.sigma[i] = ed + l1 * e + l2 * m.qd[2 + i] + l3 * m.q[2 + i];
    h.psi[i] = eta[i] - r.acceleration[i] + l1 * ed + l2 * eta[2 + i] + l3 * m.qd[2 + i];
    for (int j = 0; j < 2; ++j) h.gamma(i, j) = inv(i, j) + l2 * inv(2 + i, j);
  }
  return h;
}

ReferenceSample SomeReference() {
  ReferenceSample r;
  r.position = Vec2(0.35, 0.3);
  r.velocity = Vec2(0.01, -0.02);
  r.acceleration = Vec2(0.003, 0.001);
  return r;
}

TEST(ControlLaws, NgoHongSmcEqualsEq38WithSaturation) {
  std::mt19937_64 rng(2);
  const ControllerGains g;
  const ReferenceSample r = SomeReference();
  int inside = 0, saturated = 0;
  for (int i = 0; i < 200; ++i) {
    Measurement m = RandomMeasurement(rng);
    if (i % 2 == 0) {  // near the surface: |σ| ≤ 220 × 6e-4 < Φ, the linear branch of sat
      m.q << r.position + Vec2(1e-4, -2e-4) * (i % 4), 0.0, 0.0;
      m.qd << r.velocity, 0.0, 0.0;
    }
    ControllerMemory mem = InitialMemory(g);
    const ControlOutput out = ControllerStep(ControlLaw::kNgoHongSmc, g, &mem, m, r);
    const HandTerms h = ByHand(g, m, r);
    Vec2 sat;
    for (int k = 0; k < 2; ++k) {
      const double v = h.sigma[k] / g.boundary_layer[k];
      sat[k] = std::abs(v) <= 1.0 ? v : std::copysign(1.0, v);
      (std::abs(v) <= 1.0 ? inside : saturated)++;
    }
    const Vec2 expected =
        -h.gamma.inverse() * h.psi - h.gamma.inverse() * g.k_smc_N.cwiseProduct(sat);
    EXPECT_LE((out.u_cmd - expected).cwiseAbs().maxCoeff(), 1e-9 * (1.0 + expected.norm()));
    EXPECT_LE((out.sigma - h.sigma).cwiseAbs().maxCoeff(), 1e-12);
  }
  EXPECT_GT(inside, 10);  // both branches of sat were exercised
  EXPECT_GT(saturated, 10);
}

TEST(ControlLaws, ZhuKhayatiAsmcEqualsEq17And20) {
  std::mt19937_64 rng(4);
  ControllerGains g;
  g.k_star_initial_N = 2.0;
  const ReferenceSample r = SomeReference();
  for (int i = 0; i < 100; ++i) {
    const Measurement m = RandomMeasurement(rng);
    ControllerMemory mem = InitialMemory(g);
    const ControlOutput out = ControllerStep(ControlLaw::kZhuKhayatiAsmc, g, &mem, m, r);
    const HandTerms h = ByHand(g, m, r);
    const double k = 2.0 + g.beta_N * (std::exp(h.sigma.norm()) - 1.0);  // (18)
    const Vec2 expected = -h.gamma.inverse() * h.psi - k * h.sigma / h.sigma.norm();
    EXPECT_NEAR(out.k_N, k, 1e-9 * k);
    EXPECT_LE((out.u_cmd - expected).cwiseAbs().maxCoeff(), 1e-9 * (1.0 + expected.norm()));
    EXPECT_NEAR(out.epsilon, 4.0 * g.sample_period_s * k, 1e-12 * k);  // ε = 4 T_s K (37)
  }
}

TEST(ControlLaws, AtSigmaZeroTheSwitchingTermVanishes) {
  ControllerGains g;
  ReferenceSample r;
  r.position = Vec2(0.3, 0.42);
  Measurement m;
  m.q << 0.3, 0.42, 0.0, 0.0;  // on target, hanging still: σ = 0 exactly
  for (ControlLaw law : {ControlLaw::kZhuKhayatiAsmc, ControlLaw::kProposedAsmc}) {
    ControllerMemory mem = InitialMemory(g);
    const ControlOutput out = ControllerStep(law, g, &mem, m, r);
    EXPECT_EQ(out.sigma.norm(), 0.0);
    EXPECT_EQ(out.u_sw, Vec2::Zero());
    EXPECT_EQ(out.u_cmd, out.u_eq);          // (17), σ = 0 branch
    EXPECT_EQ(out.k_N, g.k_star_initial_N);  // K = K* + β(e⁰ − 1)
    // ‖σ‖ = 0 < ε: K* decreases by α‖σ‖T_s = 0, i.e. stays.
    EXPECT_EQ(mem.k_star_N, g.k_star_initial_N);
  }
}

TEST(ControlLaws, ProposedAsmcUsesPsiHatEqualToPsiPlusTwoKappaIntegralOfSigma) {
  ControllerGains g;
  g.kappa = Vec2(4.0, 1.5);
  const ReferenceSample r = SomeReference();
  Measurement m;
  m.q << 0.36, 0.29, 0.01, -0.02;  // fixed measurement: σ constant over the steps
  ControllerMemory mem = InitialMemory(g);
  Vec2 integral = Vec2::Zero();
  for (int k = 0; k < 50; ++k) {
    const ControlOutput out = ControllerStep(ControlLaw::kProposedAsmc, g, &mem, m, r);
    const HandTerms h = ByHand(g, m, r);
    const Vec2 psi_hat = h.psi + 2.0 * g.kappa.cwiseProduct(integral);  // (21), e_Ψ(0) = 0
    EXPECT_LE((out.psi_hat - psi_hat).cwiseAbs().maxCoeff(), 1e-9 * (1.0 + psi_hat.norm()));
    const Vec2 u_eq = -h.gamma.inverse() * psi_hat;  // (22)
    EXPECT_LE((out.u_eq - u_eq).cwiseAbs().maxCoeff(), 1e-9 * (1.0 + u_eq.norm()));
    EXPECT_LE((out.u_sw + out.k_N * h.sigma / h.sigma.norm()).cwiseAbs().maxCoeff(),
              1e-9 * out.k_N);
    integral += g.sample_period_s * h.sigma;
  }
}

TEST(ControlLaws, AntiWindupFreezesTheIntegralWhileSaturated) {
  ControllerGains g;
  g.force_limit_N = 1.0;  // every command saturates
  g.anti_windup = true;
  Measurement m;
  m.q << 0.4, 0.2, 0.0, 0.0;
  ControllerMemory mem = InitialMemory(g);
  for (int k = 0; k < 10; ++k)
    ControllerStep(ControlLaw::kProposedAsmc, g, &mem, m, SomeReference());
  EXPECT_EQ(mem.sigma_integral, Vec2::Zero());
  g.anti_windup = false;
  mem = InitialMemory(g);
  for (int k = 0; k < 10; ++k)
    ControllerStep(ControlLaw::kProposedAsmc, g, &mem, m, SomeReference());
  EXPECT_GT(mem.sigma_integral.norm(), 0.0);
}

TEST(Adaptation, KStarGrowsAboveEpsilonFallsBelowAndRespectsTheFloor) {
  ControllerGains g;
  g.k_star_initial_N = 1.0;
  g.k_star_min_N = 0.5;
  const ReferenceSample r = SomeReference();
  // Off the surface: ‖σ‖ = 220 × 0.01 = 2.2 > ε = 4 T_s (K* + β(e^2.2 − 1)) ≈ 0.16, so K* grows
  // by exactly α‖σ‖T_s per sample. (ε grows like e^‖σ‖: beyond ‖σ‖ ≈ 5.5, ε > ‖σ‖ and K* falls.)
  Measurement far;
  far.q << r.position[0] + 0.01, r.position[1], 0.0, 0.0;
  far.qd << r.velocity[0], r.velocity[1], 0.0, 0.0;
  ControllerMemory mem = InitialMemory(g);
  double k_star = 1.0;
  for (int k = 0; k < 20; ++k) {
    const ControlOutput out = ControllerStep(ControlLaw::kZhuKhayatiAsmc, g, &mem, far, r);
    ASSERT_GT(out.sigma.norm(), out.epsilon);
    EXPECT_NEAR(out.k_star_N, k_star, 1e-12);
    k_star += g.alpha * out.sigma.norm() * g.sample_period_s;
    EXPECT_NEAR(mem.k_star_N, k_star, 1e-12);
  }
  // Close to the surface: ‖σ‖ = 1e-3 < ε (≥ 4 T_s × 0.5 = 2e-3 even at the floor), K* falls by
  // α‖σ‖T_s per sample, down to the floor.
  Measurement near;
  near.q << r.position[0], r.position[1], 0.0, 0.0;
  near.qd << r.velocity[0] + 1e-3, r.velocity[1], 0.0, 0.0;
  double previous = mem.k_star_N;
  bool reached_floor = false;
  for (int k = 0; k < 400000 && !reached_floor; ++k) {
    const ControlOutput out = ControllerStep(ControlLaw::kZhuKhayatiAsmc, g, &mem, near, r);
    ASSERT_LT(out.sigma.norm(), out.epsilon);
    const double expected =
        std::max(0.5, previous - g.alpha * out.sigma.norm() * g.sample_period_s);
    ASSERT_NEAR(mem.k_star_N, expected, 1e-12);
    reached_floor = mem.k_star_N == 0.5;
    previous = mem.k_star_N;
  }
  EXPECT_TRUE(reached_floor);
  ControllerStep(ControlLaw::kZhuKhayatiAsmc, g, &mem, near, r);
  EXPECT_EQ(mem.k_star_N, 0.5);
}

TEST(Adaptation, ExponentCapLimitsK) {
  ControllerGains g;
  g.exp_sigma_cap = 2.0;
  Measurement far;
  far.q << 0.3, 0.0, 0.0, 0.0;  // ‖σ‖ ≈ 150 × 0.3 = 45 without a cap: e^45
  ControllerMemory mem = InitialMemory(g);
  ReferenceSample r;
  r.position = Vec2(0.3, 0.3);
  const ControlOutput out = ControllerStep(ControlLaw::kProposedAsmc, g, &mem, far, r);
  EXPECT_NEAR(out.k_N, g.k_star_initial_N + g.beta_N * (std::exp(2.0) - 1.0), 1e-12);
}

TEST(ControlLaws, PassiveIsZero) {
  const ControllerGains g;
  ControllerMemory mem = InitialMemory(g);
  std::mt19937_64 rng(9);
  const ControlOutput out =
      ControllerStep(ControlLaw::kPassive, g, &mem, RandomMeasurement(rng), SomeReference());
  EXPECT_EQ(out.u_cmd, Vec2::Zero());
}

TEST(Gains, ValidationNamesTheField) {
  ControllerGains g;
  g.surface.lambda3[1] = 16.0;  // λ32/λ22 < 0 violates (14)
  try {
    g.Validate();
    FAIL();
  } catch (const ParameterError& e) {
    EXPECT_EQ(e.field(), "lambda3/1");
  }
  g = ControllerGains{};
  g.nominal.rope_length_m = 0.0;
  try {
    g.Validate();
    FAIL();
  } catch (const ParameterError& e) {
    EXPECT_EQ(e.field(), "nominal/rope_length_m");
  }
  ControllerGains{}.Validate();  // the paper's gains are valid
}

}  // namespace
}  // namespace cranebench
