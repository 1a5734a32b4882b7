// laws/lqr/lqr_design.hpp against independent derivations: the linearisation against finite
// differences of the full nonlinear crane model (plant/), the discretisation against the Taylor
// series in long double, every design of lqr_cases.hpp stabilising with a small residual (both
// recomputed here in long double), and the refusals of weights without a stabilising gain.
// (lqr_vs_scipy.py checks the Riccati solutions against SciPy's.)
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <numbers>
#include <string>

#include "lqr_cases.hpp"
#include "lqr_design.hpp"
#include "plant/crane_model.hpp"
#include "plant/crane_parameters.hpp"

namespace cranebench::law_test {
namespace {

using lqr::Channel;

CraneParameters PlantOf(const lqr::NominalCrane& c) {
  CraneParameters p;
  p.trolley_mass_kg = c.trolley_mass_kg;
  p.payload_mass_kg = c.payload_mass_kg;
  p.rope_length_m = c.rope_length_m;
  p.gravity_mps2 = c.gravity_mps2;
  p.trolley_viscous_friction_Nspm = c.trolley_viscous_friction_Nspm;
  p.swing_damping_Nmsprad = c.swing_damping_Nmsprad;
  return p;
}

// [ȧ, u̇, ä, ü] of the channel from the full model with the ship still, the other channel's
// coordinates at rest, the trolley anywhere on the rails (nothing depends on where).
lqr::Vector<4> ChannelRate(const CraneParameters& plant, Channel channel, const lqr::Vector<4>& x,
                           double force) {
  const int a = channel == Channel::kXDelta ? kX : kY;
  const int u = channel == Channel::kXDelta ? kDelta : kTheta;
  Vec4 q(0.3, -0.2, 0.0, 0.0), qd = Vec4::Zero();
  q[a] += x(0);
  q[u] = x(1);
  qd[a] = x(2);
  qd[u] = x(3);
  CraneModel model;
  ComputeCraneModel(plant, q, qd, ShipState{}, &model);
  Vec4 input = Vec4::Zero();
  input[a] = force;
  const Vec4 qdd = SolveAcceleration(model, input);
  return {qd[a], qd[u], qdd[a], qdd[u]};
}

// Central differences about the hanging payload at rest, F = 0: the columns of A and B.
lqr::LinearSystem<4> FiniteDifferences(const lqr::NominalCrane& crane, Channel channel) {
  const CraneParameters plant = PlantOf(crane);
  const double h = 1e-6;
  lqr::LinearSystem<4> out;
  for (int j = 0; j < 4; ++j) {
    lqr::Vector<4> dx = lqr::Vector<4>::Zero();
    dx(j) = h;
    out.a.col(j) =
        (ChannelRate(plant, channel, dx, 0.0) - ChannelRate(plant, channel, -dx, 0.0)) / (2 * h);
  }
  const double hf = 1e-4;  // the model is linear in F: any step, the rounding smaller
  out.b = (ChannelRate(plant, channel, lqr::Vector<4>::Zero(), hf) -
           ChannelRate(plant, channel, lqr::Vector<4>::Zero(), -hf)) /
          (2 * hf);
  return out;
}

const Channel kChannels[] = {Channel::kXDelta, Channel::kYTheta};

// With and without the nominal's viscous friction and swing damping, short and long ropes.
TEST(LqrDesign, LinearisationMatchesFiniteDifferencesOfTheCraneModel) {
  const lqr::NominalCrane cranes[] = {
      LqrCrane(3.0, 0.73, 0.32), LqrCrane(3.0, 0.73, 0.32, 5.0, 0.004),
      LqrCrane(3.0, 1.4, 0.2, 0.0, 0.05), LqrCrane(50.0, 20.0, 2.0, 30.0, 0.0)};
  for (const lqr::NominalCrane& crane : cranes) {
    for (Channel channel : kChannels) {
      const lqr::LinearSystem<4> design = lqr::LinearizeChannel(crane, channel);
      const lqr::LinearSystem<4> fd = FiniteDifferences(crane, channel);
      const std::string where = std::string(lqr::ChannelName(channel)) +
                                ", b = " + std::to_string(crane.trolley_viscous_friction_Nspm) +
                                ", d = " + std::to_string(crane.swing_damping_Nmsprad) +
                                ", l = " + std::to_string(crane.rope_length_m);
      for (int i = 0; i < 4; ++i) {
        for (int j = 0; j < 4; ++j) {
          EXPECT_NEAR(design.a(i, j), fd.a(i, j), 1e-6 * std::max(1.0, std::abs(fd.a(i, j))))
              << "A(" << i << ", " << j << "), " << where;
        }
        EXPECT_NEAR(design.b(i), fd.b(i), 1e-6 * std::max(1.0, std::abs(fd.b(i))))
            << "B(" << i << "), " << where;
      }
    }
  }
  // b = d = 0: the linearisation of controllers/sliding_analysis.hpp, entry by entry.
  const lqr::LinearSystem<4> y = lqr::LinearizeChannel(LqrCrane(3.0, 0.73, 0.32), Channel::kYTheta);
  EXPECT_DOUBLE_EQ(y.a(2, 1), 0.73 * 9.81 / 3.0);  // ä = (F − s m_p g u)/m_t, s = −1
  EXPECT_DOUBLE_EQ(y.a(3, 1), -9.81 * 3.73 / (3.0 * 0.32));
  EXPECT_DOUBLE_EQ(y.b(3), -1.0 / (3.0 * 0.32));  // ü = s F/(m_t l)
  EXPECT_EQ(y.a(2, 2), 0.0);
  EXPECT_EQ(y.a(3, 3), 0.0);
}

using LongMatrix = Eigen::Matrix<long double, 4, 4>;
using LongVector = Eigen::Matrix<long double, 4, 1>;

// e^{AT} = Σ (AT)^k/k! and ∫_0^T e^{As} ds B = Σ A^k T^{k+1}/(k+1)! B, summed in long double
// until the terms stop counting.
lqr::LinearSystem<4> SeriesDiscretisation(const lqr::LinearSystem<4>& c, double t) {
  const LongMatrix a = c.a.cast<long double>();
  const LongVector b = c.b.cast<long double>();
  const long double tl = t;
  LongMatrix term = LongMatrix::Identity();  // (AT)^k/k!
  LongMatrix sum_a = term;
  LongMatrix sum_integral = LongMatrix::Identity() * tl;  // Σ A^k T^{k+1}/(k+1)!
  for (int k = 1; k < 200; ++k) {
    term = term * a * tl / static_cast<long double>(k);
    sum_a += term;
    const LongMatrix integral_term = term * tl / static_cast<long double>(k + 1);
    sum_integral += integral_term;
    if (term.norm() < 1e-30L && integral_term.norm() < 1e-30L) break;
  }
  lqr::LinearSystem<4> out;
  out.a = sum_a.cast<double>();
  out.b = (sum_integral * b).cast<double>();
  return out;
}

TEST(LqrDesign, DiscretisationMatchesTheSeries) {
  for (const LqrCase& c : LqrCases()) {
    for (Channel channel : kChannels) {
      const lqr::LinearSystem<4> continuous = lqr::LinearizeChannel(c.crane, channel);
      for (double t : {1e-3, 1e-2, 0.1}) {
        const lqr::LinearSystem<4> exact = lqr::DiscretizeZeroOrderHold(continuous, t);
        const lqr::LinearSystem<4> series = SeriesDiscretisation(continuous, t);
        EXPECT_LE((exact.a - series.a).norm(), 1e-12 * series.a.norm())
            << c.name << " " << lqr::ChannelName(channel) << " T = " << t;
        EXPECT_LE((exact.b - series.b).norm(), 1e-12 * series.b.norm())
            << c.name << " " << lqr::ChannelName(channel) << " T = " << t;
      }
    }
  }
}

TEST(LqrDesign, IntegralActionIsTheLawsEulerSum) {
  const lqr::LinearSystem<4> d = lqr::DiscretizeZeroOrderHold(
      lqr::LinearizeChannel(LqrCrane(3.0, 0.73, 0.32), Channel::kXDelta), 1e-3);
  const lqr::LinearSystem<5> i = lqr::AddIntegralAction(d, 1e-3);
  EXPECT_TRUE((i.a.topLeftCorner<4, 4>() == d.a));
  EXPECT_TRUE((i.b.head<4>() == d.b));
  EXPECT_TRUE((i.a.row(4) == (lqr::Row<5>() << 1e-3, 0, 0, 0, 1).finished()));
  EXPECT_TRUE((i.a.col(4).head<4>() == lqr::Vector<4>::Zero()));
  EXPECT_EQ(i.b(4), 0.0);
}

TEST(LqrDesign, EveryCaseIsStabilisingWithASmallResidual) {
  // Zero-padded to five states, the residual and the gain come out padded with zeros too.
  using M = Eigen::Matrix<long double, 5, 5>;
  using V = Eigen::Matrix<long double, 5, 1>;
  for (const LqrCase& c : LqrCases()) {
    for (Channel channel : kChannels) {
      const std::string where = std::string(c.name) + " " + lqr::ChannelName(channel);
      lqr::ChannelDesign d;
      char message[512] = "";
      ASSERT_TRUE(lqr::DesignChannel(c.crane, channel, c.sample_period_s, c.weights, &d, message,
                                     sizeof message))
          << where << ": " << message;
      const int n = d.states;
      ASSERT_EQ(n, c.weights.integral_action ? 5 : 4) << where;
      for (int j = n; j < 5; ++j) {
        EXPECT_EQ(d.riccati.k(j), 0.0) << where;
        EXPECT_EQ(d.riccati.p.col(j).norm(), 0.0) << where;
        EXPECT_EQ(d.system.a.col(j).norm() + d.system.a.row(j).norm() + std::abs(d.system.b(j)),
                  0.0)
            << where;
      }
      // The residual and K = (R + BᵀPB)⁻¹BᵀPA, in long double from the design's doubles.
      const M a = d.system.a.cast<long double>();
      const V b = d.system.b.cast<long double>();
      const M p = d.riccati.p.cast<long double>();
      const M q = d.q_diagonal.cast<long double>().asDiagonal();
      const long double r = c.weights.input;
      const V pb = p * b;
      const Eigen::Matrix<long double, 1, 5> bpa = pb.transpose() * a;
      const long double denominator = r + b.dot(pb);
      const M residual = a.transpose() * p * a - bpa.transpose() * bpa / denominator + q - p;
      EXPECT_LE(static_cast<double>(residual.norm() / p.norm()), 1e-13) << where;
      EXPECT_LE(d.riccati.relative_residual, 1e-13) << where;
      const Eigen::Matrix<long double, 1, 5> k = bpa / denominator;
      EXPECT_LE(static_cast<double>((k - d.riccati.k.cast<long double>()).norm() / k.norm()), 1e-13)
          << where;
      // P symmetric positive semidefinite.
      EXPECT_EQ((d.riccati.p - d.riccati.p.transpose()).norm(), 0.0) << where;
      const Eigen::SelfAdjointEigenSolver<lqr::Matrix<5>> eigen_p(d.riccati.p);
      EXPECT_GE(eigen_p.eigenvalues().minCoeff(), -1e-10 * eigen_p.eigenvalues().maxCoeff())
          << where;
      // Every pole of A_d − B_d K strictly inside the unit circle.
      const Eigen::MatrixXd closed = (d.system.a - d.system.b * d.riccati.k).topLeftCorner(n, n);
      const Eigen::VectorXcd poles = Eigen::EigenSolver<Eigen::MatrixXd>(closed).eigenvalues();
      ASSERT_EQ(poles.size(), n);
      for (int i = 0; i < n; ++i) {
        EXPECT_LT(std::abs(poles(i)), 1.0 - 1e-12) << where << ": pole " << poles(i);
      }
      EXPECT_NEAR(poles.cwiseAbs().maxCoeff(), d.riccati.spectral_radius, 1e-12) << where;
    }
  }
}

// The optimal cost from x_0 is x_0ᵀ P x_0: the closed loop summed over enough samples gives it,
// and any other gain costs more (a check of P and K that shares nothing with the solver).
TEST(LqrDesign, PIsTheCostOfTheClosedLoopAndKBeatsItsNeighbours) {
  const lqr::NominalCrane crane = LqrCrane(3.0, 0.73, 0.32);
  lqr::ChannelDesign d;
  char message[256] = "";
  ASSERT_TRUE(lqr::DesignChannel(crane, Channel::kYTheta, 1e-2,
                                 LqrWeights(100, 100, 1, 1, 100, 1e-3), &d, message,
                                 sizeof message))
      << message;
  const lqr::Vector<5> x0 = (lqr::Vector<5>() << 0.1, -0.3, 0.2, 0.5, 0.01).finished();
  auto cost = [&](const lqr::Row<5>& k) {
    lqr::Vector<5> x = x0;
    double total = 0.0;
    for (int i = 0; i < 200000; ++i) {
      const double f = -k.dot(x);
      total += x.dot(d.q_diagonal.cwiseProduct(x)) + 1e-3 * f * f;
      x = d.system.a * x + d.system.b * f;
    }
    return total;
  };
  const double optimal = x0.dot(d.riccati.p * x0);
  EXPECT_NEAR(cost(d.riccati.k), optimal, 1e-9 * optimal);
  for (int j = 0; j < 5; ++j) {
    for (double factor : {0.99, 1.01}) {
      lqr::Row<5> k = d.riccati.k;
      k(j) *= factor;
      EXPECT_GT(cost(k), optimal) << "K(" << j << ") × " << factor;
    }
  }
}

std::string Refusal(const lqr::NominalCrane& crane, double t, const lqr::Weights& w) {
  lqr::ChannelDesign d;
  char message[512] = "";
  if (lqr::DesignChannel(crane, Channel::kXDelta, t, w, &d, message, sizeof message)) return "";
  return message;
}

TEST(LqrDesign, RefusesWeightsThatLeaveAModeOnTheCircleUndetectable) {
  const lqr::NominalCrane paper = LqrCrane(3.0, 0.73, 0.32);
  EXPECT_EQ(Refusal(paper, 1e-3, LqrWeights(0, 100, 1, 1, 0, 1e-3)),
            "q_position_per_m2: with a zero weight on the trolley position (and no integral "
            "action) the position mode (an integrator at z = 1) is not detectable, so no "
            "stabilising LQR gain exists");
  // Friction and damping make every other mode decay; the position still integrates.
  EXPECT_EQ(Refusal(LqrCrane(3.0, 0.73, 0.32, 5.0, 0.004), 1e-3, LqrWeights(0, 0, 0, 0, 0, 1))
                .substr(0, 19),
            "q_position_per_m2: ");
  lqr::Weights integral = LqrWeights(100, 100, 1, 1, 0, 1e-3);
  integral.integral_action = true;
  EXPECT_EQ(Refusal(paper, 1e-3, integral),
            "q_integral_per_m2s2: with integral action and a zero weight on the integral of the "
            "trolley error the integral mode (an integrator at z = 1) is not detectable, so no "
            "stabilising LQR gain exists");
  // With the integral weighted, the position needs no weight of its own.
  EXPECT_EQ(Refusal(paper, 1e-3, LqrWeights(0, 0, 0, 0, 1, 1e-3)), "");
  // Neither does the undamped swing: the position weight sees it.
  EXPECT_EQ(Refusal(paper, 1e-3, LqrWeights(1, 0, 0, 0, 0, 1e-3)), "");
}

TEST(LqrDesign, RefusesBadArgumentsNamingThem) {
  const lqr::NominalCrane paper = LqrCrane(3.0, 0.73, 0.32);
  EXPECT_EQ(Refusal(paper, 1e-3, LqrWeights(100, 100, 1, 1, 0, 0)),
            "r_per_N2: must be finite and > 0, got 0");
  EXPECT_EQ(Refusal(paper, 1e-3, LqrWeights(100, -1, 1, 1, 0, 1e-3)),
            "q_angle_per_rad2: must be finite and >= 0, got -1");
  EXPECT_EQ(Refusal(paper, 0.0, LqrWeights(100, 100, 1, 1, 0, 1e-3)),
            "sample_period_s: must be finite and > 0, got 0");
  EXPECT_EQ(Refusal(LqrCrane(3.0, 0.73, 0.0), 1e-3, LqrWeights(100, 100, 1, 1, 0, 1e-3)),
            "rope_length_m: the nominal crane's value must be finite and > 0, got 0");
}

// Sampled at a multiple of half the swing's period π/ω the swing pair of A_d collapses onto
// z = ±1 and B_d loses it: no gain can damp it and the design is refused, naming every weight of
// the channel (none of them is at fault alone); 0.1 % off π/ω it is designed, barely.
TEST(LqrDesign, RefusesASamplingPeriodThatHidesTheSwing) {
  const lqr::NominalCrane paper = LqrCrane(3.0, 0.73, 0.32);
  const double omega = std::sqrt(9.81 * 3.73 / (3.0 * 0.32));
  const lqr::Weights w = LqrWeights(100, 100, 1, 1, 0, 1e-3);
  for (double multiple : {1.0, 2.0}) {
    const std::string refusal = Refusal(paper, multiple * std::numbers::pi / omega, w);
    EXPECT_EQ(refusal.rfind("q_position_per_m2, q_angle_per_rad2, q_velocity_s2_per_m2, "
                            "q_angle_rate_s2_per_rad2, r_per_N2: x-delta channel: ",
                            0),
              0u)
        << refusal;
  }
  lqr::ChannelDesign d;
  char message[512] = "";
  ASSERT_TRUE(lqr::DesignChannel(paper, Channel::kXDelta, 1.001 * std::numbers::pi / omega, w, &d,
                                 message, sizeof message))
      << message;
  EXPECT_GT(d.riccati.spectral_radius, 0.99);
}

// The doubling's own guards, without the structural refusals in front: the 4-state channel with
// no weight on the position (its mode on the circle unseen) has no stabilising solution, and the
// solver says so rather than returning a gain.
TEST(LqrDesign, SolverRefusesAnUndetectableSystemByItself) {
  const lqr::LinearSystem<4> d = lqr::DiscretizeZeroOrderHold(
      lqr::LinearizeChannel(LqrCrane(3.0, 0.73, 0.32), Channel::kXDelta), 1e-3);
  lqr::RiccatiSolution<4> solution;
  char message[256] = "";
  EXPECT_FALSE(lqr::SolveRiccati<4>(d, lqr::Vector<4>(0, 100, 1, 1), 1e-3, &solution, message,
                                    sizeof message));
  EXPECT_NE(std::string(message).find("no stabilising solution"), std::string::npos) << message;
  // The same with the position weighted: solved.
  EXPECT_TRUE(lqr::SolveRiccati<4>(d, lqr::Vector<4>(100, 100, 1, 1), 1e-3, &solution, message,
                                   sizeof message))
      << message;
}

}  // namespace
}  // namespace cranebench::law_test
