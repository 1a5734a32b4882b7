// Physics checks of the derived crane model (docs/design.md#plant): M symmetric positive definite, an
// independent Newton–Euler computation of q̈, and the printed entries of (4) that are right, with
// the errata documented where the printed model is wrong.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <random>

#include "core/error.hpp"
#include "plant/crane_model.hpp"
#include "support/hyper_dual.hpp"

namespace cranebench {
namespace {

using testing::HyperDual;

struct RandomState {
  Vec4 q, qd;
  ShipState ship;
};

// Random states well inside the physical range: swings up to ±1.2 rad, ship angles up to ±0.3 rad
// (far beyond Sea State 3, to exercise every trigonometric term), heave acceleration included.
RandomState DrawState(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  RandomState s;
  s.q << 0.5 * u(rng), 0.5 * u(rng), 1.2 * u(rng), 1.2 * u(rng);
  s.qd << 0.5 * u(rng), 0.5 * u(rng), 2.0 * u(rng), 2.0 * u(rng);
  s.ship = ShipState{0.3 * u(rng), 0.3 * u(rng), 1.0 * u(rng), 0.3 * u(rng), 0.3 * u(rng),
                     1.0 * u(rng), 0.2 * u(rng), 0.3 * u(rng), 2.0 * u(rng)};
  return s;
}

CraneParameters PaperParameters() {
  return CraneParameters{};
}

TEST(CraneModel, MassMatrixIsSymmetricPositiveDefiniteWithShipMoving) {
  std::mt19937_64 rng(1);
  const CraneParameters p = PaperParameters();
  for (int i = 0; i < 1000; ++i) {
    const RandomState s = DrawState(rng);
    CraneModel m;
    ComputeCraneModel(p, s.q, s.qd, s.ship, &m);
    // Exact symmetry is expected: M = Σ m_i J_iᵀ J_i is formed as a Gram matrix; allow rounding.
    EXPECT_LE((m.mass - m.mass.transpose()).cwiseAbs().maxCoeff(), 1e-15) << "state " << i;
    Eigen::SelfAdjointEigenSolver<Mat4> eig(m.mass);
    // Smallest eigenvalue is bounded below by m_p l² cos²θ-like terms; at |θ| ≤ 1.2 it stays
    // ≥ ~0.0095 kg m² for the paper's parameters, so 1e-3 is a safe, meaningful floor.
    EXPECT_GT(eig.eigenvalues().minCoeff(), 1e-3) << "state " << i;
  }
}

// The ground-truth kinematics (2)–(3), transcribed from the paper where they are printed cleanly,
// evaluated on hyper-dual numbers. Returns p_t and p_l.
template <typename T>
void PrintedKinematics(const CraneParameters& p, const std::array<T, 4>& q, T phi, T psi, T z,
                       std::array<T, 3>* pt, std::array<T, 3>* pl) {
  using std::cos;
  using std::sin;
  using testing::cos;
  using testing::sin;
  const T x = q[0], y = q[1], d = q[2], th = q[3];
  const double h = p.crane_height_m, l = p.rope_length_m;
  (*pt)[0] = x * cos(psi) + y * sin(psi) * sin(phi) + h * sin(psi) * cos(phi);
  (*pt)[1] = y * cos(phi) - h * sin(phi);
  (*pt)[2] = z - x * sin(psi) + y * cos(psi) * sin(phi) + h * cos(psi) * cos(phi);
  (*pl)[0] = (*pt)[0] - l * cos(th) * sin(d);
  (*pl)[1] = (*pt)[1] + l * sin(th);
  (*pl)[2] = (*pt)[2] - l * cos(th) * cos(d);
}

// Accelerations p̈_t, p̈_l of the printed kinematics along q(τ) = q + q̇ τ + ½ q̈ τ² with the ship
// moving likewise, at τ = 0: the ε1ε2 part of the hyper-dual evaluation at τ = ε1 + ε2.
void KinematicAccelerations(const CraneParameters& p, const RandomState& s, const Vec4& qdd,
                            Vec3* at, Vec3* al, Vec3* rope_dir) {
  const HyperDual tau(0.0, 1.0, 1.0, 0.0);
  auto path = [&](double v, double vd, double vdd) {
    return HyperDual(v) + HyperDual(vd) * tau + HyperDual(0.5 * vdd) * tau * tau;
  };
  std::array<HyperDual, 4> q;
  for (int i = 0; i < 4; ++i) q[i] = path(s.q[i], s.qd[i], qdd[i]);
  const HyperDual phi = path(s.ship.roll, s.ship.roll_rate, s.ship.roll_acc);
  const HyperDual psi = path(s.ship.pitch, s.ship.pitch_rate, s.ship.pitch_acc);
  const HyperDual z = path(s.ship.heave, s.ship.heave_rate, s.ship.heave_acc);
  std::array<HyperDual, 3> pt, pl;
  PrintedKinematics(p, q, phi, psi, z, &pt, &pl);
  for (int k = 0; k < 3; ++k) {
    (*at)[k] = pt[k].d;
    (*al)[k] = pl[k].d;
    (*rope_dir)[k] = (pl[k].a - pt[k].a) / p.rope_length_m;
  }
}

TEST(CraneModel, NewtonEulerGivesTheSameAccelerations) {
  // Newton–Euler with the payload a point mass pulled by the rope tension T along the rope and the
  // trolley on its rails (rail reaction N along the ship's z axis R e_3):
  //   m_p p̈_l = −T r − m_p g e_Z + F
  //   m_t p̈_t = (u_x+Δ_x) R e_1 + (u_y+Δ_y) R e_2 + N R e_3 + T r − m_t g e_Z
  // p̈ is affine in q̈ (from the hyper-dual kinematics); 6 equations in q̈ (4), T, N.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const CraneParameters p = PaperParameters();
  double worst = 0.0;
  for (int i = 0; i < 50; ++i) {
    const RandomState s = DrawState(rng);
    const Vec2 rail_force(20.0 * u(rng), 20.0 * u(rng));
    const Vec3 payload_force(8.0 * u(rng), 8.0 * u(rng), 8.0 * u(rng));

    CraneModel m;
    ComputeCraneModel(p, s.q, s.qd, s.ship, &m);
    Vec4 generalized = m.payload_jacobian.transpose() * payload_force;
    generalized.head<2>() += rail_force;
    const Vec4 qdd_model = SolveAcceleration(m, generalized);

    Vec3 at0, al0, r;
    KinematicAccelerations(p, s, Vec4::Zero(), &at0, &al0, &r);
    Eigen::Matrix<double, 3, 4> At, Al;
    for (int j = 0; j < 4; ++j) {
      Vec3 at, al, rr;
      KinematicAccelerations(p, s, Vec4::Unit(j), &at, &al, &rr);
      At.col(j) = at - at0;
      Al.col(j) = al - al0;
    }
    const Mat3 rot = ShipRotation(s.ship.roll, s.ship.pitch);
    const double g = p.gravity_mps2;
    // Unknowns z = [q̈(4), T, N].
    Eigen::Matrix<double, 6, 6> A = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> b;
    A.block<3, 4>(0, 0) = p.payload_mass_kg * Al;
    A.block<3, 1>(0, 4) = r;
    b.head<3>() = -p.payload_mass_kg * al0 - p.payload_mass_kg * g * Vec3::UnitZ() + payload_force;
    A.block<3, 4>(3, 0) = p.trolley_mass_kg * At;
    A.block<3, 1>(3, 4) = -r;
    A.block<3, 1>(3, 5) = -rot.col(2);
    b.tail<3>() = -p.trolley_mass_kg * at0 + rail_force[0] * rot.col(0) +
                  rail_force[1] * rot.col(1) - p.trolley_mass_kg * g * Vec3::UnitZ();
    const Eigen::Matrix<double, 6, 1> z = A.fullPivLu().solve(b);
    worst = std::max(worst, (z.head<4>() - qdd_model).cwiseAbs().maxCoeff());
  }
  std::printf("Newton-Euler vs Lagrange: max |dq''| = %.3e over 50 states\n", worst);
  // Both are exact to rounding: q̈ is O(10–100) here, so agreement to 1e-10 leaves ~4 digits of
  // margin over double rounding and catches any wrong term (errors of the printed kind are O(1)).
  EXPECT_LE(worst, 1e-10);
}

// Entries of the printed M of (4) that docs/design.md#plant lists as right, and m13 in its corrected form.
TEST(CraneModel, PrintedMassEntriesThatAreRightAgree) {
  std::mt19937_64 rng(3);
  const CraneParameters p = PaperParameters();
  const double mt = p.trolley_mass_kg, mp = p.payload_mass_kg, l = p.rope_length_m;
  for (int i = 0; i < 200; ++i) {
    const RandomState s = DrawState(rng);
    CraneModel m;
    ComputeCraneModel(p, s.q, s.qd, s.ship, &m);
    const double d = s.q[kDelta], th = s.q[kTheta], phi = s.ship.roll, psi = s.ship.pitch;
    const Mat4& M = m.mass;
    const double tol = 1e-13;  // closed forms vs Gram matrix: rounding only
    EXPECT_NEAR(M(0, 0), mt + mp, tol);
    EXPECT_NEAR(M(0, 1), 0.0, tol);
    EXPECT_NEAR(M(2, 3), 0.0, tol);
    // Erratum: printed m13 = −m_p l cosθ cos(δ−θ); the derivation gives cos(δ−ψ).
    EXPECT_NEAR(M(0, 2), -mp * l * std::cos(th) * std::cos(d - psi), tol);
    EXPECT_GT(std::abs(M(0, 2) - (-mp * l * std::cos(th) * std::cos(d - th))), 1e-6)
        << "the printed m13 would have been accepted";
    EXPECT_NEAR(M(0, 3), mp * l * std::sin(th) * std::sin(d - psi), tol);
    EXPECT_NEAR(M(1, 1), mt + mp, tol);
    EXPECT_NEAR(M(1, 2), mp * l * std::sin(phi) * std::cos(th) * std::sin(d - psi), tol);
    EXPECT_NEAR(M(1, 3),
                mp * l * std::sin(phi) * std::sin(th) * std::cos(d - psi) +
                    mp * l * std::cos(phi) * std::cos(th),
                tol);
    EXPECT_NEAR(M(2, 2), mp * l * l * std::cos(th) * std::cos(th), tol);
    EXPECT_NEAR(M(3, 3), mp * l * l, tol);
  }
}

// Rows x and y of n at δ̇ = θ̇ = 0 (where the garbled c13, c14, c23, c24 drop out):
//   n_x = c12 ẏ + g1 − f_d1,   n_y = c21 ẋ + g2 − f_d2, with the printed c12, c21, g1, f_d1, f_d2
// and g2 corrected: printed −(g−z̈) sinφ cosψ is +(g+z̈) sinφ cosψ, printed −ψ̇ x sinφ is −ψ̈ x sinφ.
TEST(CraneModel, PrintedRowsXAndYAgreeWithErrataApplied) {
  std::mt19937_64 rng(5);
  const CraneParameters p = PaperParameters();
  const double M = p.trolley_mass_kg + p.payload_mass_kg, h = p.crane_height_m, g = p.gravity_mps2;
  for (int i = 0; i < 200; ++i) {
    RandomState s = DrawState(rng);
    s.qd[kDelta] = s.qd[kTheta] = 0.0;
    CraneModel m;
    ComputeCraneModel(p, s.q, s.qd, s.ship, &m);
    const double x = s.q[kX], y = s.q[kY], xd = s.qd[kX], yd = s.qd[kY];
    const double phi = s.ship.roll, phid = s.ship.roll_rate, phidd = s.ship.roll_acc;
    const double psi = s.ship.pitch, psid = s.ship.pitch_rate, psidd = s.ship.pitch_acc;
    const double zdd = s.ship.heave_acc;
    const double c12 = M * psid * std::sin(phi), c21 = -c12;
    const double g1 = -M * psid * psid * x +
                      M * (psidd * std::sin(phi) + 2 * psid * phid * std::cos(phi)) * y -
                      M * (g + zdd) * std::sin(psi);
    const double fd1 = -h * M * (psidd * std::cos(phi) - 2 * psid * phid * std::sin(phi)) -
                       M * yd * psid * std::sin(phi);
    const double g2_corrected =
        -M * psidd * x * std::sin(phi) -
        M * (psid * psid * std::sin(phi) * std::sin(phi) + phid * phid) * y +
        M * (g + zdd) * std::cos(psi) * std::sin(phi);
    const double fd2 = h * M * (psid * psid * std::sin(phi) * std::cos(phi) + phidd) +
                       M * xd * psid * std::sin(phi);
    EXPECT_NEAR(m.bias[kX], c12 * yd + g1 - fd1, 1e-12);
    EXPECT_NEAR(m.bias[kY], c21 * xd + g2_corrected - fd2, 1e-12);
    // The printed gravity term of g2 would be off by 2 M g sinφ cosψ (plus heave terms).
    const double g2_printed = g2_corrected - M * (g + zdd) * std::cos(psi) * std::sin(phi) -
                              M * (g - zdd) * std::cos(psi) * std::sin(phi);
    if (std::abs(std::sin(phi)) > 0.05) {
      EXPECT_GT(std::abs(m.bias[kY] - (c21 * xd + g2_printed - fd2)), 1e-3);
    }
  }
}

TEST(CraneModel, HangingEquilibriumWithShipStillHasNoBias) {
  const CraneParameters p = PaperParameters();
  CraneModel m;
  ComputeCraneModel(p, Vec4(0.3, 0.1, 0.0, 0.0), Vec4::Zero(), ShipState{}, &m);
  // Gravity loads only the vertical direction, which no coordinate moves along at δ = θ = 0.
  EXPECT_LE(m.bias.cwiseAbs().maxCoeff(), 1e-15);
}

TEST(CraneParameters, ValidationNamesTheField) {
  CraneParameters p;
  p.payload_mass_kg = -1.0;
  try {
    p.Validate();
    FAIL() << "expected ParameterError";
  } catch (const ParameterError& e) {
    EXPECT_EQ(e.field(), "payload_mass_kg");
    EXPECT_EQ(e.reason(), "must be > 0, got -1");
  }
  p = CraneParameters{};
  p.rope_length_m = std::nan("");
  EXPECT_THROW(p.Validate(), ParameterError);
  p = CraneParameters{};
  p.swing_damping_Nmsprad = -0.1;
  try {
    p.Validate();
    FAIL();
  } catch (const ParameterError& e) {
    EXPECT_EQ(e.field(), "swing_damping_Nmsprad");
  }
}

}  // namespace
}  // namespace cranebench
