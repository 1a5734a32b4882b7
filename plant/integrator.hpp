// Sampled-data integration of the plant: the input u is held constant over each interval
// [t_k, t_{k+1}) (zero-order hold) and the integrator stops exactly at every requested time and at
// every disturbance breakpoint inside the interval, so a pulse that starts between two samples is
// integrated from its true start time.
//
// Methods (results/INTEGRATOR_STUDY.md has the measured cost and accuracy of each; README
// "Accuracy bar" the bar every default meets; clang-format off: its reflow breaks the columns):
// clang-format off
//   adams       SUNDIALS CVODE 6.x Adams–Moulton with the fixed-point nonlinear solver (the crane
//               is not stiff). The default of `run` and of the shipped paper scenarios.
//   bdf         CVODE BDF with Newton and a dense linear solver.
//   erk         the project's own embedded explicit Runge–Kutta pair (`tableau`:
//               dormand-prince-5-4, the default, or bogacki-shampine-3-2), one step per sample
//               interval when its error estimate passes, adaptive sub-steps when it does not. The
//               fast path of sweeps and tunes: a step restarts nothing (one-step method), the pair
//               is FSAL, and the evaluation at the end of a step (ship sample, M, n, J_l) serves
//               the next sample's observation and the next step's first stage, so a step costs
//               one model evaluation fewer than the pair has stages.
//   arkode-erk  SUNDIALS ARKODE ERKStep with the same tableaux, ERKStepReset at every sample (so
//               the input jump costs no history), for the study.
//   rk4         classical fixed-step RK4 with `rk4_substeps` steps per sample (cross-check).
// clang-format on
//
// The local error estimate of erk and arkode-erk is the weighted RMS norm of the embedded
// difference, ‖e‖ = sqrt(mean_i (e_i / (rtol |y_i| + atol))²), 1 = exactly at tolerance; its
// maximum and mean over the accepted steps are in the solver statistics.
//
// CVODE: the ReInit after every input change is optional (`reinit_on_input_change`, default off;
// `initial_step_s` skips the initial-step estimate at each restart), CVODE is always restarted at a
// disturbance breakpoint, and `max_order` caps the method order (CVodeSetMaxOrd).
//
// Every SUNDIALS object is owned by RAII; one SUNContext per integrator, so runs on different
// threads share nothing.
#pragma once

#include <concepts>
#include <limits>
#include <memory>
#include <string>
#include <type_traits>

#include "core/fields.hpp"
#include "plant/plant.hpp"

namespace cranebench {

enum class IntegrationMethod { kAdams, kBdf, kRk4, kErk, kArkodeErk };

// Embedded explicit Runge–Kutta pairs of erk and arkode-erk: Bogacki–Shampine 3(2) (4 stages,
// FSAL) and Dormand–Prince 5(4) (7 stages, FSAL); for ARKODE, ARKODE_BOGACKI_SHAMPINE_4_2_3 and
// ARKODE_DORMAND_PRINCE_7_4_5.
enum class ErkTableau { kBogackiShampine32, kDormandPrince54 };

inline constexpr FieldChoice kIntegrationMethodNames[] = {
    {"adams", static_cast<int>(IntegrationMethod::kAdams)},
    {"bdf", static_cast<int>(IntegrationMethod::kBdf)},
    {"rk4", static_cast<int>(IntegrationMethod::kRk4)},
    {"erk", static_cast<int>(IntegrationMethod::kErk)},
    {"arkode-erk", static_cast<int>(IntegrationMethod::kArkodeErk)}};
inline constexpr FieldChoice kErkTableauNames[] = {
    {"bogacki-shampine-3-2", static_cast<int>(ErkTableau::kBogackiShampine32)},
    {"dormand-prince-5-4", static_cast<int>(ErkTableau::kDormandPrince54)}};

// "adams", "bdf", "rk4", "erk", "arkode-erk"; "bogacki-shampine-3-2", "dormand-prince-5-4".
const char* IntegrationMethodName(IntegrationMethod method);
const char* ErkTableauName(ErkTableau tableau);

struct IntegratorSettings {
  IntegrationMethod method = IntegrationMethod::kAdams;
  ErkTableau tableau = ErkTableau::kDormandPrince54;  // erk, arkode-erk
  // The CVODE default chosen by the integrator study (results/INTEGRATOR_STUDY.md): the cheapest
  // CVODE setting that meets the accuracy bar (README "Accuracy bar") on every shipped scenario,
  // with CVODE's own order selection (a cap of 2 or 5 costs accuracy or saves nothing).
  double relative_tolerance = 1e-9;
  double absolute_tolerance = 1e-11;
  int rk4_substeps = 10;                // RK4 steps per sample interval
  bool reinit_on_input_change = false;  // CVodeReInit at every AdvanceTo with a new input
  long max_steps_per_interval = 20000;  // steps (erk: attempted steps) per AdvanceTo call
  double max_step_s = 0.0;              // 0 = no limit
  int max_order = 0;                    // CVODE method order cap; 0 = CVODE's own (12 Adams, 5 BDF)
  double initial_step_s = 0.0;  // CVODE: first step at start and after a ReInit; 0 = estimate

  void Validate() const;  // throws ParameterError naming the field: the table's ranges
  friend bool operator==(const IntegratorSettings&, const IntegratorSettings&) = default;
};

// The keys of "simulation/integrator" (core/fields.hpp).
template <class Self, class Visitor>
requires std::same_as<std::remove_const_t<Self>, IntegratorSettings>
void VisitFields(Self& s, Visitor&& visit) {
  visit(
      Field(
          "method",
          "adams: CVODE Adams–Moulton, fixed-point; bdf: CVODE BDF, Newton, dense; rk4: fixed-step "
          "classical RK4; erk: the project's own embedded explicit Runge–Kutta pair (one "
          "step per sample when its error estimate passes, adaptive sub-steps when not); "
          "arkode-erk: SUNDIALS ARKODE ERKStep, reset at every sample")
          .Names(kIntegrationMethodNames),
      s.method);
  visit(Field("tableau", "the pair of erk and arkode-erk").Names(kErkTableauNames), s.tableau);
  visit(Field("relative_tolerance", "rtol (CVODE, erk, arkode-erk)")
            .Unit("-")
            .Range(Positive())
            .ThenRange(AtLeast(1e-15, "(below double precision)")),
        s.relative_tolerance);
  visit(Field("absolute_tolerance", "atol (CVODE, erk, arkode-erk)")
            .Unit("m, rad, m/s, rad/s")
            .Range(Positive()),
        s.absolute_tolerance);
  visit(Field("rk4_substeps", "RK4 steps per sample interval").Unit("-").Range(InRange(1, 100000)),
        s.rk4_substeps);
  visit(Field("reinit_on_input_change", "CVodeReInit at every sample with a new input"),
        s.reinit_on_input_change);
  visit(Field("max_steps_per_interval",
              "steps per sample interval (CVODE mxstep; erk: attempted steps)")
            .Unit("-")
            .Range(WithoutValue(AtLeast(1))),
        s.max_steps_per_interval);
  visit(Field("max_step_s", "largest step; 0 = no limit")
            .Unit("s")
            .Range(WithoutValue(NonNegative("(0 = no limit)"))),
        s.max_step_s);
  visit(Field("max_order", "CVODE's order cap (CVodeSetMaxOrd); 0 = CVODE's own (12 Adams, 5 BDF)")
            .Unit("-")
            .Range(InRange(0, 12, "(0 = CVODE default)")),
        s.max_order);
  visit(Field("initial_step_s", "CVODE's first step, at start and after a ReInit; 0 = estimate")
            .Unit("s")
            .Range(NonNegative("(0 = CVODE's estimate)")),
        s.initial_step_s);
}

struct SolverStats {
  long steps = 0;
  long rhs_evaluations = 0;
  long error_test_failures = 0;
  long nonlinear_iterations = 0;
  long nonlinear_convergence_failures = 0;
  long reinits = 0;           // CVodeReInit calls (breakpoints, input changes, recoveries)
  long recovery_reinits = 0;  // retries of an interval after a convergence/error-test failure
  // Evaluations of the crane model (M, n, J_l) made by the integrator. For CVODE and ARKODE one
  // per RHS evaluation; for erk and rk4 fewer than rhs_evaluations, since a stage at the end of a
  // step is reused by the next step's first stage.
  long model_evaluations = 0;
  // erk, arkode-erk: the weighted RMS norm of the embedded error estimate (1 = at tolerance), max
  // and mean over the accepted steps. NaN for the methods without an estimate (CVODE, rk4).
  double local_error_max = std::numeric_limits<double>::quiet_NaN();
  double local_error_mean = std::numeric_limits<double>::quiet_NaN();
};

struct IntegrationStatus {
  bool ok = true;
  std::string reason;        // empty when ok
  bool recoverable = false;  // a CVODE convergence/error-test failure, worth one restart
};

class PlantIntegrator {
 public:
  PlantIntegrator(const Plant& plant, const IntegratorSettings& settings, double t0,
                  const Vec8& y0);
  ~PlantIntegrator();
  PlantIntegrator(const PlantIntegrator&) = delete;
  PlantIntegrator& operator=(const PlantIntegrator&) = delete;

  // Integrates from time() to t_next > time() with u held. On failure the state stays at the
  // last good time and the status says why (solver flag name, non-finite state).
  IntegrationStatus AdvanceTo(double t_next, const Vec2& u);

  double time() const { return t_; }
  const Vec8& state() const { return y_; }
  // The plant evaluated at (time(), state()): kept from the last stage of the step that ended
  // there (erk, rk4), else computed now. Valid until the next AdvanceTo.
  const Plant::Evaluation& evaluation();
  SolverStats stats() const;

 private:
  struct Cvode;  // the SUNDIALS objects (pimpl keeps sundials headers out of this one)
  struct Arkode;

  IntegrationStatus AdvanceOneStep(double t_next);  // erk, rk4
  IntegrationStatus AdvanceCvode(double t_next);
  IntegrationStatus AdvanceArkode(double t_next);
  IntegrationStatus ReInit();
  // One explicit Runge–Kutta step of size h from (t_, y_) with the tableau; writes the new state
  // and, for a pair, the weighted error norm. The evaluation at the end is left in end_eval_ when
  // the tableau is FSAL (its last stage is there), else computed on acceptance by the caller.
  double TryStep(double h, bool end_at_breakpoint, Vec8* y_new);
  // The next stop inside (time(), t_next]: a disturbance breakpoint or t_next itself.
  struct Segment {
    double stop;
    bool at_breakpoint;  // the stop is a discontinuity of the disturbance
  };
  Segment NextSegment(double t_next);

  const Plant& plant_;
  IntegratorSettings settings_;
  double t_;
  Vec8 y_;
  Vec2 u_ = Vec2::Zero();
  bool u_initialized_ = false;
  std::size_t next_breakpoint_ = 0;
  // The plant at (t_, y_) (valid when eval_valid_), and scratch for a step's end.
  Plant::Evaluation eval_, end_eval_, stage_eval_;
  bool eval_valid_ = false;
  double h_next_ = 0.0;  // erk: the step to try next (0 = the whole interval)
  // Counters of the one-step methods and of restarts.
  long own_steps_ = 0;
  long own_rhs_ = 0;
  long own_rejected_ = 0;
  long model_evaluations_ = 0;
  long reinits_ = 0;
  long recovery_reinits_ = 0;
  double error_max_ = 0.0, error_sum_ = 0.0;
  long error_count_ = 0;
  double interval_start_t_ = 0.0;  // start of the current AdvanceTo, for a restart
  Vec8 interval_start_y_ = Vec8::Zero();
  std::size_t interval_start_breakpoint_ = 0;
  SolverStats banked_;  // CVODE counters from before the last CVodeReInit
  std::unique_ptr<Cvode> cvode_;
  std::unique_ptr<Arkode> arkode_;
};

}  // namespace cranebench
