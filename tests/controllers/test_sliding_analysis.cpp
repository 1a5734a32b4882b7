// The sliding-dynamics analysis (controllers/sliding_analysis.hpp) against the full nonlinear
// closed loop, the pole placement against its own analysis, and the (37) numbers of docs/design.md#controllers.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <string>
#include <vector>

#include "controllers/controller.hpp"
#include "controllers/sliding_analysis.hpp"
#include "core/error.hpp"
#include "plant/plant.hpp"

namespace cranebench {
namespace {

using Complex = std::complex<double>;
using Mat8 = Eigen::Matrix<double, 8, 8>;

constexpr double kG = 9.81;

SlidingSurface PaperSurface() {
  return SlidingSurface{};  // (37): the defaults of SlidingSurface
}

// ẋ = f(x, u(x)) of the continuous-time loop: the Ngo–Hong SMC evaluated at the state itself (no
// sampling, no hold), exact model (nominal = plant), ship still, constant target, no force limit.
struct SmcLoop {
  CraneParameters params;
  ControllerGains gains;
  ReferenceSettings reference;

  Vec8 Derivative(const Plant& plant, const Vec8& y) const {
    Measurement m;
    m.t = 0.0;
    m.q = y.head<4>();
    m.qd = y.tail<4>();
    m.ship = ShipState{};
    const ReferenceSample ref =
        EvaluateReference(reference, gains.nominal.crane_height_m, 0.0, m.ship);
    ControllerMemory memory = InitialMemory(gains);
    const ControlOutput out = ControllerStep(ControlLaw::kNgoHongSmc, gains, &memory, m, ref);
    return plant.Derivative(0.0, y, out.u_cmd);
  }
};

SmcLoop MakeLoop(const CraneParameters& params, const SlidingSurface& surface, const Vec2& k_smc,
                 const Vec2& boundary_layer) {
  SmcLoop loop;
  loop.params = params;
  loop.gains.nominal = params;
  loop.gains.surface = surface;
  loop.gains.k_smc_N = k_smc;
  loop.gains.boundary_layer = boundary_layer;
  loop.gains.Validate();
  loop.reference.kind = ReferenceKind::kConstant;
  loop.reference.center_m = Vec2(0.3, 0.3);
  return loop;
}

// Greedy nearest matching of each expected value to a distinct computed one; returns the worst
// distance relative to max(1, |expected|).
double WorstMatch(std::vector<Complex> computed, const std::vector<Complex>& expected) {
  double worst = 0.0;
  for (const Complex& e : expected) {
    auto best = std::min_element(
        computed.begin(), computed.end(),
        [&](const Complex& a, const Complex& b) { return std::abs(a - e) < std::abs(b - e); });
    worst = std::max(worst, std::abs(*best - e) / std::max(1.0, std::abs(e)));
    computed.erase(best);
  }
  return worst;
}

struct LoopCase {
  const char* name;
  CraneParameters params;
  SlidingSurface surface;
  Vec2 k_smc;
  Vec2 boundary_layer;
};

std::vector<LoopCase> LoopCases() {
  CraneParameters c2;  // c2-uncertainty's true payload, here believed too: the masses drop out
  c2.payload_mass_kg = 1.4;
  c2.rope_length_m = 0.2;
  return {
      {"paper (37), Phi = 0.5", CraneParameters{}, PaperSurface(), Vec2(80, 150), Vec2(0.5, 0.5)},
      {"paper (37), Phi = 1e3", CraneParameters{}, PaperSurface(), Vec2(80, 150), Vec2(1e3, 1e3)},
      {"placed 4/0.5/2 at l = 0.32", CraneParameters{},
       PlaceSlidingPoles({4.0, 0.5, 2.0}, 0.32, kG), Vec2(80, 150), Vec2(0.5, 0.5)},
      {"placed 2/0.7/1 at l = 0.2, m_p = 1.4", c2, PlaceSlidingPoles({2.0, 0.7, 1.0}, 0.2, kG),
       Vec2(30, 10), Vec2(0.2, 0.4)},
  };
}

// (a) The σ = 0 polynomial (*) against a numerical linearisation of the full nonlinear loop.
TEST(SlidingAnalysis, PolynomialRootsAreEigenvaluesOfTheLinearisedNonlinearLoop) {
  for (const LoopCase& c : LoopCases()) {
    SCOPED_TRACE(c.name);
    const SmcLoop loop = MakeLoop(c.params, c.surface, c.k_smc, c.boundary_layer);
    const Plant plant(c.params, ShipMotion(), Disturbances());
    Vec8 equilibrium = Vec8::Zero();
    equilibrium.head<2>() = loop.reference.center_m;  // ship still: crane frame = inertial frame
    // At the hanging equilibrium on target σ = 0 and every force vanishes: the rounding of
    // 0.3 − 0.3 and sin(0) is exactly zero.
    EXPECT_LE(loop.Derivative(plant, equilibrium).cwiseAbs().maxCoeff(), 1e-12);

    // Central differences, step 1e-6 on every state (m, rad, m/s, rad/s: all O(0.1–1) scales).
    // σ stays below λ1·1e-6 ≤ 2.2e-4 ≪ Φ, so sat(σ/Φ) is linear and f is smooth (trig and a
    // 4×4 solve). Truncation ~h²/6·|f'''| ≈ 1e-13 relative; rounding ~ε·|x|/h ≈ 1e-10 relative
    // to the largest entries (~1e5 for λ1 K/Φ terms).
    const double h = 1e-6;
    Mat8 jacobian;
    for (int j = 0; j < 8; ++j) {
      Vec8 plus = equilibrium, minus = equilibrium;
      plus[j] += h;
      minus[j] -= h;
      jacobian.col(j) = (loop.Derivative(plant, plus) - loop.Derivative(plant, minus)) / (2 * h);
    }
    const Eigen::EigenSolver<Mat8> solver(jacobian, false);
    std::vector<Complex> eigenvalues(solver.eigenvalues().data(), solver.eigenvalues().data() + 8);

    std::vector<Complex> expected;
    for (SwingChannel ch : {SwingChannel::kXDelta, SwingChannel::kYTheta}) {
      const ChannelAnalysis a = AnalyzeChannel(c.surface, ch, c.params.rope_length_m, kG);
      expected.insert(expected.end(), a.poles.begin(), a.poles.end());
      // Reaching dynamics: σ̇ = Ψ + Γu = −K sat(σ/Φ) with the exact model → −K_i/Φ_i.
      const int i = static_cast<int>(ch);
      expected.emplace_back(-c.k_smc[i] / c.boundary_layer[i], 0.0);
    }
    // The Jacobian carries ~1e-10 relative noise, which the eigenvalues amplify by their condition
    // number (the loop is far from normal: entries span 1e-4 … 1e5). Measured worst: 1.3e-10
    // (paper, Φ = 0.5); 1e-8 of max(1, |λ|) keeps a margin of ~100 while a sign error in (*)
    // (e.g. the y–θ flip dropped) moves the poles by O(1).
    const double worst = WorstMatch(eigenvalues, expected);
    EXPECT_LE(worst, 1e-8);
    std::printf("  %-40s worst relative eigenvalue mismatch %.2e\n", c.name, worst);
  }
}

// The y–θ sign flip is real: the same λ's with λ22, λ32 negated do NOT give the loop's poles.
TEST(SlidingAnalysis, DroppingTheYThetaSignFlipContradictsTheLoop) {
  const SlidingSurface paper = PaperSurface();
  const ChannelAnalysis right = AnalyzeChannel(paper, SwingChannel::kYTheta, 0.32, kG);
  SlidingSurface flipped = paper;
  flipped.lambda2[1] = -paper.lambda2[1];
  flipped.lambda3[1] = -paper.lambda3[1];
  // Analysing the flipped y entries as if they were x entries reproduces the y–θ polynomial.
  SlidingSurface as_x = paper;
  as_x.lambda1[0] = paper.lambda1[1];
  as_x.lambda2[0] = -paper.lambda2[1];
  as_x.lambda3[0] = -paper.lambda3[1];
  const ChannelAnalysis same = AnalyzeChannel(as_x, SwingChannel::kXDelta, 0.32, kG);
  for (int k = 0; k < 4; ++k) EXPECT_EQ(right.coefficients[k], same.coefficients[k]);
  // While the unflipped reading (λ32 = −16 taken as an x-type λ31) is not even Hurwitz.
  SlidingSurface wrong = paper;
  wrong.lambda1[0] = paper.lambda1[1];
  wrong.lambda2[0] = paper.lambda2[1];
  wrong.lambda3[0] = paper.lambda3[1];
  EXPECT_FALSE(AnalyzeChannel(wrong, SwingChannel::kXDelta, 0.32, kG).hurwitz);
}

TEST(SlidingAnalysis, PolynomialIsSpecSection5) {
  const SlidingSurface paper = PaperSurface();
  const CubicCoefficients x =
      SlidingPolynomial(ChannelOf(paper, SwingChannel::kXDelta), SwingChannel::kXDelta, 0.32, kG);
  const CubicCoefficients y =
      SlidingPolynomial(ChannelOf(paper, SwingChannel::kYTheta), SwingChannel::kYTheta, 0.32, kG);
  // (l + λ21) s³ + (l λ11 + λ31) s² + g s + g λ11; y: λ22 → −λ22, λ32 → −λ32. One rounding each.
  const CubicCoefficients x_expected = {0.32 + 1e-4, 0.32 * 220 + 21, kG, kG * 220};
  const CubicCoefficients y_expected = {0.32 + 1e-4, 0.32 * 150 + 16, kG, kG * 150};
  for (int k = 0; k < 4; ++k) {
    EXPECT_NEAR(x[k], x_expected[k], 1e-12 * std::abs(x_expected[k]));
    EXPECT_NEAR(y[k], y_expected[k], 1e-12 * std::abs(y_expected[k]));
  }
}

// (b) Placed λ's, analysed again, give back the requested poles.
TEST(SlidingAnalysis, PlacedSurfaceHasTheRequestedPoles) {
  int cases = 0;
  double worst = 0.0;
  for (double wn : {0.5, 2.0, 4.0, 10.0}) {
    for (double zeta : {0.05, 0.3, 0.5, 0.9, 1.5}) {
      for (double pole : {0.3, 2.0, 25.0}) {
        for (double l : {0.1, 0.2, 0.32, 2.0}) {
          const PolePlacement target{wn, zeta, pole};
          const SlidingSurface s = PlaceSlidingPoles(target, l, kG);
          // Requested poles; ζ ≥ 1 gives two real ones. ζ = 1 exactly (a double root, whose
          // computed value is only √ε accurate) is left out on purpose.
          std::vector<Complex> requested;
          if (zeta < 1.0) {
            const Complex upper(-zeta * wn, wn * std::sqrt(1.0 - zeta * zeta));
            requested = {upper, std::conj(upper)};
          } else {
            const double r = wn * std::sqrt(zeta * zeta - 1.0);
            requested = {Complex(-zeta * wn + r, 0.0), Complex(-zeta * wn - r, 0.0)};
          }
          requested.emplace_back(-pole, 0.0);
          for (SwingChannel ch : {SwingChannel::kXDelta, SwingChannel::kYTheta}) {
            SCOPED_TRACE(std::string(SwingChannelName(ch)) + " wn=" + std::to_string(wn) +
                         " zeta=" + std::to_string(zeta) + " pole=" + std::to_string(pole) +
                         " l=" + std::to_string(l));
            const ChannelAnalysis a = AnalyzeChannel(s, ch, l, kG);
            const std::vector<Complex> got(a.poles.begin(), a.poles.end());
            // Relative to each pole's own magnitude, not to max(1, |p|).
            for (const Complex& want : requested) {
              double best = 1e300;
              for (const Complex& p : got) best = std::min(best, std::abs(p - want));
              const double relative = best / std::abs(want);
              EXPECT_LE(relative, 1e-9);
              worst = std::max(worst, relative);
            }
            EXPECT_TRUE(a.hurwitz);
            EXPECT_EQ(a.has_oscillatory_pair, zeta < 1.0);
            if (zeta < 1.0) {
              EXPECT_NEAR(a.natural_frequency_radps, wn, 1e-9 * wn);
              EXPECT_NEAR(a.damping_ratio, zeta, 1e-9);
            }
            ++cases;
          }
        }
      }
    }
  }
  std::printf("  %d placements, worst relative pole error %.2e\n", cases, worst);
}

TEST(SlidingAnalysis, RetunedSurfaceValues) {
  // ωn = 4, ζ = 0.5, p = 2 at l = 0.32: c2 = 6, c1 = 24, c0 = 32 →
  // λ1 = 4/3, λ2 = ±(g/24 − 0.32), λ3 = ±(6 g/24 − 0.32·4/3).
  const SlidingSurface s = PlaceSlidingPoles({4.0, 0.5, 2.0}, 0.32, kG);
  EXPECT_NEAR(s.lambda1[0], 4.0 / 3.0, 1e-15);
  EXPECT_NEAR(s.lambda1[1], 4.0 / 3.0, 1e-15);
  EXPECT_NEAR(s.lambda2[0], kG / 24 - 0.32, 1e-15);
  EXPECT_NEAR(s.lambda2[1], -(kG / 24 - 0.32), 1e-15);
  EXPECT_NEAR(s.lambda3[0], 6 * kG / 24 - 0.32 * 4 / 3, 1e-14);
  EXPECT_NEAR(s.lambda3[1], -(6 * kG / 24 - 0.32 * 4 / 3), 1e-14);
  ControllerGains g;
  g.surface = s;
  EXPECT_NO_THROW(g.Validate());  // (14) holds for this target
}

// (c) docs/design.md#controllers: for (37) the oscillatory pair is barely damped.
TEST(SlidingAnalysis, PaperGainsLeaveTheSwingNearlyUndamped) {
  const SlidingSurface paper = PaperSurface();
  for (double l : {0.32, 0.2}) {
    for (SwingChannel ch : {SwingChannel::kXDelta, SwingChannel::kYTheta}) {
      const ChannelAnalysis a = AnalyzeChannel(paper, ch, l, kG);
      std::printf(
          "  (37) %s l=%.2f: poles %.6g%+.6gi, %.6g%+.6gi, %.6g; wn %.6g rad/s, zeta %.6g, "
          "slowest tau %.6g s, Hurwitz %s\n",
          std::string(SwingChannelName(ch)).c_str(), l, a.poles[0].real(), a.poles[0].imag(),
          a.poles[1].real(), a.poles[1].imag(), a.poles[2].real(), a.natural_frequency_radps,
          a.damping_ratio, a.slowest_time_constant_s, a.hurwitz ? "yes" : "no");
      ASSERT_TRUE(a.has_oscillatory_pair);
      // Routh: λ31 > λ11 λ21 (21 > 0.022) and −λ32 > −λ12 λ22 (16 > 0.015): Hurwitz.
      EXPECT_TRUE(a.hurwitz);
      EXPECT_GT(a.damping_ratio, 0.0);
      // docs/design.md#controllers: ζ ≈ 0.003. Measured ζ = 0.00253 (x–δ), 0.00399 (y–θ) at l = 0.32 and 0.00423,
      // 0.00655 at l = 0.2; slowest τ = 81, 52, 41, 27 s.
      EXPECT_LT(a.damping_ratio, 0.01);
      EXPECT_GT(a.slowest_time_constant_s, 25.0);  // the slow swing decay docs/design.md#controllers reports
      EXPECT_EQ(a.slowest_time_constant_s, a.time_constants_s[0]);  // sorted slowest first
    }
  }
  const ChannelAnalysis x = AnalyzeChannel(paper, SwingChannel::kXDelta, 0.32, kG);
  EXPECT_NEAR(x.damping_ratio, 0.003, 0.001);
}

// The header's bound: with λ1 and a3 = l + λ2 fixed, no λ3 makes the swing decay faster than
// ρ_max = g/(8 a3 λ1), reached with the real pole at −2λ1 (c2* = 2λ1 + g/(4 a3 λ1)).
TEST(SlidingAnalysis, SwingDecayRateIsBoundedForFixedLambda1) {
  const double l = 0.32, lambda1 = 220.0;
  for (double lambda2 : {1e-4, 0.01, 0.3}) {
    const double a3 = l + lambda2;
    const double bound = kG / (8.0 * a3 * lambda1);
    const double optimal_lambda3 = (2.0 * lambda1 + kG / (4.0 * a3 * lambda1)) * a3 - l * lambda1;
    SlidingSurface s = PaperSurface();
    s.lambda1[0] = lambda1;
    s.lambda2[0] = lambda2;
    s.lambda3[0] = optimal_lambda3;
    const ChannelAnalysis best = AnalyzeChannel(s, SwingChannel::kXDelta, l, kG);
    // A simple pair and a well separated real pole: the roots are accurate to ~1e-13.
    EXPECT_NEAR(1.0 / best.slowest_time_constant_s, bound, 1e-9 * bound);
    EXPECT_NEAR(best.poles[2].real(), -2.0 * lambda1, 1e-9 * lambda1);
    for (double lambda3 = 1e-3; lambda3 < 1e5; lambda3 *= 1.05) {
      s.lambda3[0] = lambda3;
      const ChannelAnalysis a = AnalyzeChannel(s, SwingChannel::kXDelta, l, kG);
      const double rate = -a.poles[0].real();  // the slowest pole's decay rate
      EXPECT_LE(rate, bound * (1.0 + 1e-9)) << "lambda2 = " << lambda2 << ", lambda3 = " << lambda3;
      // docs/design.md#controllers's looser statement, for the record.
      EXPECT_LT(rate, kG / (2.0 * l * lambda1));
    }
  }
}

TEST(SlidingAnalysis, NonHurwitzAndDegenerateSurfaces) {
  SlidingSurface s = PaperSurface();
  // Routh for x–δ: λ31 > λ11 λ21. λ21 = 1, λ31 = 0.5·λ11 breaks it.
  s.lambda2[0] = 1.0;
  s.lambda3[0] = 0.5 * s.lambda1[0];
  const ChannelAnalysis a = AnalyzeChannel(s, SwingChannel::kXDelta, 0.32, kG);
  EXPECT_FALSE(a.hurwitz);
  EXPECT_TRUE(std::isinf(a.slowest_time_constant_s));
  EXPECT_LT(*std::min_element(a.time_constants_s.begin(), a.time_constants_s.end()), 0.0);

  // l + s_c λ2 = 0: Γ singular.
  s = PaperSurface();
  s.lambda2[0] = -0.32;
  try {
    AnalyzeChannel(s, SwingChannel::kXDelta, 0.32, kG);
    ADD_FAILURE() << "expected ParameterError";
  } catch (const ParameterError& e) {
    EXPECT_EQ(e.field(), "lambda2/0");
    EXPECT_NE(e.reason().find("Gamma (16) is singular"), std::string::npos) << e.what();
  }
  s = PaperSurface();
  s.lambda2[1] = 0.2;
  try {
    AnalyzeChannel(s, SwingChannel::kYTheta, 0.2, kG);
    ADD_FAILURE() << "expected ParameterError";
  } catch (const ParameterError& e) {
    EXPECT_EQ(e.field(), "lambda2/1");
    EXPECT_EQ(e.reason(),
              "l - lambda2 = 0 at l = 0.2 m: Gamma (16) is singular, the sliding dynamics lose "
              "an order and no control law is defined");
  }
  try {
    AnalyzeChannel(PaperSurface(), SwingChannel::kXDelta, -1.0, kG);
    ADD_FAILURE() << "expected ParameterError";
  } catch (const ParameterError& e) {
    EXPECT_STREQ(e.what(), "rope_length_m: must be > 0, got -1");
  }
}

TEST(SlidingAnalysis, ParsePolePlacement) {
  const PolePlacement p = ParsePolePlacement("pole=2,wn=4,zeta=0.5");
  EXPECT_EQ(p.natural_frequency_radps, 4.0);
  EXPECT_EQ(p.damping_ratio, 0.5);
  EXPECT_EQ(p.real_pole_radps, 2.0);
  struct Bad {
    const char* text;
    const char* message;
  };
  for (const Bad& b : {
           Bad{"wn=4,zeta=0.5", "pole: missing (form: wn=4,zeta=0.5,pole=2)"},
           Bad{"wn=4,zeta=0.5,pole=2,wn=3", "wn: given twice"},
           Bad{"wn=4,zeta=0.5,p=2", "place: unknown key 'p' (known: wn, zeta, pole)"},
           Bad{"wn=4,zeta=half,pole=2", "zeta: expected a number, got 'half'"},
           Bad{"wn=4,zeta=,pole=2", "zeta: expected a number, got ''"},
           Bad{"wn=4,zeta=0.5,pole=2x", "pole: expected a number, got '2x'"},
           Bad{"wn=4,zeta 0.5,pole=2",
               "place: expected key=value, got 'zeta 0.5' (form: wn=4,zeta=0.5,pole=2)"},
           Bad{"", "place: expected key=value, got '' (form: wn=4,zeta=0.5,pole=2)"},
           Bad{"wn=-4,zeta=0.5,pole=2", "wn: must be > 0, got -4"},
           Bad{"wn=4,zeta=0,pole=2", "zeta: must be > 0, got 0"},
           Bad{"wn=4,zeta=0.5,pole=inf", "pole: must be > 0, got inf"},
       }) {
    try {
      ParsePolePlacement(b.text);
      ADD_FAILURE() << "accepted '" << b.text << "'";
    } catch (const ParameterError& e) {
      EXPECT_STREQ(e.what(), b.message) << b.text;
    }
  }
}

}  // namespace
}  // namespace cranebench
