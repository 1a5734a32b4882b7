// The one-step methods (erk: the project's own embedded pairs; arkode-erk; rk4) and the CVODE
// options max_order and initial_step_s: order of convergence of each tableau, what the error
// estimate and the step control do, that the evaluation kept from a step's last stage is the
// plant at the new state bit for bit, and that the CVODE options reach CVODE.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/error.hpp"
#include "plant/integrator.hpp"
#include "support/disturbance_fixtures.hpp"
#include "support/passive_plant.hpp"

namespace cranebench {
namespace {

Vec8 SwingState(double delta, double theta) {
  Vec8 y0 = Vec8::Zero();
  y0 << 0.3, 0.0, delta, theta, 0.0, 0.0, 0.0, 0.0;
  return y0;
}

IntegratorSettings Method(IntegrationMethod method,
                          ErkTableau tableau = ErkTableau::kBogackiShampine32) {
  IntegratorSettings s;
  s.method = method;
  s.tableau = tableau;
  return s;
}

// Integrates with samples of `period` and a constant input (an easy ZOH), returns the end state.
Vec8 RunTo(const Plant& plant, const IntegratorSettings& s, const Vec8& y0, double period,
           double duration, const Vec2& u = Vec2(2.0, -1.0), SolverStats* stats = nullptr) {
  PlantIntegrator integ(plant, s, 0.0, y0);
  const long n = std::lround(duration / period);
  for (long k = 1; k <= n; ++k) {
    const IntegrationStatus st = integ.AdvanceTo(static_cast<double>(k) * period, u);
    EXPECT_TRUE(st.ok) << st.reason;
    if (!st.ok) break;
  }
  if (stats != nullptr) *stats = integ.stats();
  return integ.state();
}

Vec8 Reference(const Plant& plant, const Vec8& y0, double period, double duration) {
  // CVODE's own order selection (up to 12): the reference grade.
  const IntegratorSettings tight = test_support::ReferenceSettings(1e-13, 1e-15);
  return RunTo(plant, tight, y0, period, duration);
}

struct OrderCase {
  const char* name;
  IntegratorSettings settings;
  int order;
  double coarse_period;  // chosen so the finest run's error stays ≫ the reference's ~1e-12
};

TEST(OneStepIntegrators, EachTableauConvergesAtItsOrder) {
  // With tolerances so loose that every step passes, erk takes exactly one step per sample, so
  // halving the sample period must divide the global error by 2^p: 8 for Bogacki–Shampine (3),
  // 32 for Dormand–Prince (5) and 16 for RK4. A wrong coefficient drops the order to ≤ 2, so
  // the window [0.75, 1.35]·2^p is wide for asymptotics yet far from any lower order.
  const Plant plant(CraneParameters{}, ShipMotion::SeaState3(), Disturbances{});
  IntegratorSettings bs = Method(IntegrationMethod::kErk);
  IntegratorSettings dp = Method(IntegrationMethod::kErk, ErkTableau::kDormandPrince54);
  for (IntegratorSettings* s : {&bs, &dp}) {
    s->relative_tolerance = 1e3;
    s->absolute_tolerance = 1e3;
  }
  IntegratorSettings rk4 = Method(IntegrationMethod::kRk4);
  rk4.rk4_substeps = 1;
  const std::vector<OrderCase> cases = {{"bogacki-shampine-3-2", bs, 3, 0.01},
                                        {"dormand-prince-5-4", dp, 5, 0.04},
                                        {"rk4", rk4, 4, 0.02}};
  const Vec8 y0 = SwingState(0.4, -0.3);
  const double duration = 2.0;
  for (const OrderCase& c : cases) {
    std::vector<double> errors;
    for (double period : {c.coarse_period, c.coarse_period / 2, c.coarse_period / 4}) {
      SolverStats stats;
      const Vec8 y = RunTo(plant, c.settings, y0, period, duration, Vec2(2.0, -1.0), &stats);
      errors.push_back((y - Reference(plant, y0, period, duration)).cwiseAbs().maxCoeff());
      EXPECT_EQ(stats.steps, std::lround(duration / period)) << c.name << ": one step per sample";
    }
    for (std::size_t i = 1; i < errors.size(); ++i) {
      const double ratio = errors[i - 1] / errors[i];
      std::printf("%-22s error %.3e -> %.3e, ratio %.2f (2^%d = %d)\n", c.name, errors[i - 1],
                  errors[i], ratio, c.order, 1 << c.order);
      EXPECT_GT(ratio, 0.75 * (1 << c.order)) << c.name;
      EXPECT_LT(ratio, 1.35 * (1 << c.order)) << c.name;
    }
  }
}

TEST(OneStepIntegrators, ErrorEstimateDrivesTheStepAndStaysWithinTolerance) {
  // At a tight tolerance one 1 ms step cannot pass the test: erk must sub-step, count its
  // rejections, accept only steps whose estimate is ≤ 1, and land on every sample. The result
  // must then be close to CVODE's: the global error of a tolerance-controlled method is of the
  // order of rtol times the growth of perturbations over the run (here ~1e2 over 3 s of swing).
  const Plant plant(CraneParameters{}, ShipMotion::SeaState3(), Disturbances{});
  const Vec8 y0 = SwingState(0.5, 0.4);
  const Vec8 reference = Reference(plant, y0, 1e-3, 3.0);
  // Dormand–Prince passes rtol 1e-11 with one step per sample (estimate 0.02 measured): it
  // needs a tolerance 100× tighter to sub-step.
  for (auto [tableau, rtol] : {std::pair{ErkTableau::kBogackiShampine32, 1e-11},
                               std::pair{ErkTableau::kDormandPrince54, 1e-13}}) {
    IntegratorSettings s = Method(IntegrationMethod::kErk, tableau);
    s.relative_tolerance = rtol;
    s.absolute_tolerance = rtol * 1e-2;
    SolverStats stats;
    const Vec8 y = RunTo(plant, s, y0, 1e-3, 3.0, Vec2(2.0, -1.0), &stats);
    EXPECT_GT(stats.steps, 3000) << ErkTableauName(tableau) << ": must sub-step";
    EXPECT_LE(stats.local_error_max, 1.0);
    EXPECT_GT(stats.local_error_mean, 0.0);
    EXPECT_LE((y - reference).cwiseAbs().maxCoeff(), 1e-8) << ErkTableauName(tableau);
    std::printf("%s at rtol %.0e: %ld steps, %ld rejected, max estimate %.3f, error %.2e\n",
                ErkTableauName(tableau), rtol, stats.steps, stats.error_test_failures,
                stats.local_error_max, (y - reference).cwiseAbs().maxCoeff());
  }
  // At the default tolerance of the fast path one step per sample passes nearly always.
  IntegratorSettings s = Method(IntegrationMethod::kErk);
  s.relative_tolerance = 1e-6;
  s.absolute_tolerance = 1e-8;
  SolverStats stats;
  RunTo(plant, s, y0, 1e-3, 3.0, Vec2(2.0, -1.0), &stats);
  EXPECT_LE(stats.steps, 3030);
  EXPECT_EQ(stats.rhs_evaluations, 4 * (stats.steps + stats.error_test_failures));
  // FSAL: the first stage of each step is the last stage of the one before, so a step costs
  // three model evaluations (the first one at t = 0 aside).
  EXPECT_EQ(stats.model_evaluations, 3 * (stats.steps + stats.error_test_failures) + 1);
}

TEST(OneStepIntegrators, KeptEvaluationIsThePlantAtTheNewStateBitForBit) {
  // The closed loop observes the plant through evaluation(): for erk and rk4 it is the kept last
  // stage, which must be exactly what a fresh evaluation at (time(), state()) gives.
  const Plant plant(
      CraneParameters{}, ShipMotion::SeaState3(),
      test_support::OnePayloadPulse(0.0105, 0.004, PulseShape::kRectangular, Vec3(3.0, -2.0, 1.0)));
  IntegratorSettings rk4 = Method(IntegrationMethod::kRk4);
  rk4.rk4_substeps = 3;
  for (const IntegratorSettings& s :
       {Method(IntegrationMethod::kErk),
        Method(IntegrationMethod::kErk, ErkTableau::kDormandPrince54), rk4}) {
    PlantIntegrator integ(plant, s, 0.0, SwingState(0.2, 0.1));
    for (int k = 1; k <= 30; ++k) {
      ASSERT_TRUE(integ.AdvanceTo(k * 1e-3, Vec2(k % 2 == 0 ? 5.0 : -5.0, 1.0)).ok);
      const long before = integ.stats().model_evaluations;
      const Plant::Evaluation& kept = integ.evaluation();
      EXPECT_EQ(integ.stats().model_evaluations, before) << "no evaluation may be added";
      Plant::Evaluation fresh;
      plant.Evaluate(integ.time(), integ.state(), &fresh);
      EXPECT_EQ(kept.t, integ.time());
      EXPECT_EQ(kept.model.mass, fresh.model.mass) << "sample " << k;
      EXPECT_EQ(kept.model.bias, fresh.model.bias) << "sample " << k;
      EXPECT_EQ(kept.model.payload_jacobian, fresh.model.payload_jacobian);
      EXPECT_EQ(kept.model.payload_position, fresh.model.payload_position);
      EXPECT_EQ(kept.ship.roll_acc, fresh.ship.roll_acc);
    }
  }
}

TEST(OneStepIntegrators, RectangularPulseEdgesCostNoRejection) {
  // A step that ends at a pulse edge evaluates its last stage with the pulse's left limit, so the
  // smooth piece it integrated is what its error estimate sees: no rejected step at the edges,
  // and the X momentum changes by the impulse. (The momentum depends on the angles, so it is not
  // a linear invariant of the state: it carries the truncation error, 1.3e-11 measured for
  // Bogacki–Shampine; a pulse edge integrated with the wrong value would be off by ≥ 1e-3.)
  const Plant plant(
      CraneParameters{}, ShipMotion{},
      test_support::OnePayloadPulse(0.0123, 0.0037, PulseShape::kRectangular, Vec3(5.0, 0.0, 0.0)));
  for (ErkTableau tableau : {ErkTableau::kBogackiShampine32, ErkTableau::kDormandPrince54}) {
    IntegratorSettings s = Method(IntegrationMethod::kErk, tableau);
    s.relative_tolerance = 1e-6;
    s.absolute_tolerance = 1e-8;
    PlantIntegrator integ(plant, s, 0.0, SwingState(0.0, 0.0));
    for (int k = 1; k <= 30; ++k) ASSERT_TRUE(integ.AdvanceTo(k * 1e-3, Vec2::Zero()).ok);
    const SolverStats stats = integ.stats();
    EXPECT_EQ(stats.error_test_failures, 0) << ErkTableauName(tableau);
    // The start (12.3 ms) splits its sample; the end (16.0 ms) falls on a sample instant.
    EXPECT_EQ(stats.steps, 31);
    const Plant::Snapshot end = plant.Observe(integ.time(), integ.state());
    const CraneParameters& p = plant.params();
    const double momentum = p.trolley_mass_kg * end.model.trolley_velocity.x() +
                            p.payload_mass_kg * end.model.payload_velocity.x();
    EXPECT_NEAR(momentum / (5.0 * 0.0037), 1.0, 1e-9) << ErkTableauName(tableau);
  }
}

TEST(OneStepIntegrators, ArkodeErkTakesOneStepPerEasySampleAndReportsItsEstimate) {
  const Plant plant(CraneParameters{}, ShipMotion::SeaState3(), Disturbances{});
  const Vec8 y0 = SwingState(0.3, -0.2);
  IntegratorSettings s = Method(IntegrationMethod::kArkodeErk);
  s.relative_tolerance = 1e-6;
  s.absolute_tolerance = 1e-8;
  SolverStats stats;
  const Vec8 y = RunTo(plant, s, y0, 1e-3, 2.0, Vec2(2.0, -1.0), &stats);
  EXPECT_LE(stats.steps, 2020);
  EXPECT_GE(stats.steps, 2000);
  EXPECT_LE(stats.local_error_max, 1.0);
  // Same pair as erk's default: both must agree to the order of their tolerance.
  IntegratorSettings own = Method(IntegrationMethod::kErk);
  own.relative_tolerance = 1e-6;
  own.absolute_tolerance = 1e-8;
  const Vec8 y_own = RunTo(plant, own, y0, 1e-3, 2.0);
  EXPECT_LE((y - y_own).cwiseAbs().maxCoeff(), 1e-6);
  const Vec8 reference = Reference(plant, y0, 1e-3, 2.0);
  EXPECT_LE((y - reference).cwiseAbs().maxCoeff(), 1e-6);
}

TEST(CvodeOptions, MaxOrderAndInitialStepReachCvode) {
  // max_order 1 makes Adams a first-order method: at the same tolerance it needs many more steps
  // than the default (order up to 12). initial_step_s changes the restarts after each ReInit.
  const Plant plant(CraneParameters{}, ShipMotion::SeaState3(), Disturbances{});
  const Vec8 y0 = SwingState(0.3, -0.2);
  const IntegratorSettings base = test_support::ReferenceSettings(1e-8, 1e-10);  // order up to 12
  SolverStats free_order, order1, order2;
  RunTo(plant, base, y0, 1e-3, 1.0, Vec2(2.0, -1.0), &free_order);
  IntegratorSettings capped = base;
  capped.max_order = 1;
  RunTo(plant, capped, y0, 1e-3, 1.0, Vec2(2.0, -1.0), &order1);
  capped.max_order = 2;
  RunTo(plant, capped, y0, 1e-3, 1.0, Vec2(2.0, -1.0), &order2);
  std::printf("CVODE Adams steps in 1 s: max_order default %ld, 2: %ld, 1: %ld\n", free_order.steps,
              order2.steps, order1.steps);
  EXPECT_GT(order1.steps, 3 * order2.steps);
  EXPECT_GT(order2.steps, free_order.steps);

  // With a ReInit at every input change, a given first step replaces CVODE's estimate at each of
  // the 1000 restarts: the work changes (which way depends on the step given; the integrator
  // study measures it).
  IntegratorSettings reinit = base;
  reinit.reinit_on_input_change = true;
  SolverStats estimated, given;
  PlantIntegrator a(plant, reinit, 0.0, y0);
  reinit.initial_step_s = 1e-4;
  PlantIntegrator b(plant, reinit, 0.0, y0);
  for (int k = 1; k <= 1000; ++k) {
    const Vec2 u(k % 2 == 0 ? 3.0 : -3.0, 0.0);  // a new input at every sample
    ASSERT_TRUE(a.AdvanceTo(k * 1e-3, u).ok);
    ASSERT_TRUE(b.AdvanceTo(k * 1e-3, u).ok);
  }
  estimated = a.stats();
  given = b.stats();
  EXPECT_EQ(estimated.reinits, 1000);
  EXPECT_EQ(given.reinits, 1000);
  EXPECT_NE(estimated.rhs_evaluations, given.rhs_evaluations);
  EXPECT_NE(estimated.steps, given.steps);
}

TEST(OneStepIntegrators, RejectsBadInitialStep) {
  IntegratorSettings s;
  s.initial_step_s = -1.0;
  EXPECT_THROW(s.Validate(), ParameterError);
  s.initial_step_s = std::nan("");
  EXPECT_THROW(s.Validate(), ParameterError);
}

}  // namespace
}  // namespace cranebench
