#include "plant/integrator.hpp"

#include <arkode/arkode_erkstep.h>
#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "core/error.hpp"
#include "core/format.hpp"

namespace cranebench {

const char* IntegrationMethodName(IntegrationMethod method) {
  // The names are literals: null-terminated.
  const std::string_view name = ChoiceName(kIntegrationMethodNames, method);
  return name.empty() ? "unknown" : name.data();
}

const char* ErkTableauName(ErkTableau tableau) {
  const std::string_view name = ChoiceName(kErkTableauNames, tableau);
  return name.empty() ? "unknown" : name.data();
}

void IntegratorSettings::Validate() const {
  CheckFieldRanges(*this);
}

namespace {

// Owning handles for the C objects, released in reverse order of creation by the struct below.
struct ContextDeleter {
  void operator()(SUNContext ctx) const { SUNContext_Free(&ctx); }
};
struct VectorDeleter {
  void operator()(N_Vector v) const { N_VDestroy(v); }
};
struct CvodeMemDeleter {
  void operator()(void* mem) const { CVodeFree(&mem); }
};
struct ArkodeMemDeleter {
  void operator()(void* mem) const { ERKStepFree(&mem); }
};
struct NonlinSolDeleter {
  void operator()(SUNNonlinearSolver s) const { SUNNonlinSolFree(s); }
};
struct LinSolDeleter {
  void operator()(SUNLinearSolver s) const { SUNLinSolFree(s); }
};
struct MatrixDeleter {
  void operator()(SUNMatrix m) const { SUNMatDestroy(m); }
};

using ContextPtr = std::unique_ptr<std::remove_pointer_t<SUNContext>, ContextDeleter>;
using VectorPtr = std::unique_ptr<std::remove_pointer_t<N_Vector>, VectorDeleter>;
using CvodeMemPtr = std::unique_ptr<void, CvodeMemDeleter>;
using ArkodeMemPtr = std::unique_ptr<void, ArkodeMemDeleter>;
using NonlinSolPtr = std::unique_ptr<std::remove_pointer_t<SUNNonlinearSolver>, NonlinSolDeleter>;
using LinSolPtr = std::unique_ptr<std::remove_pointer_t<SUNLinearSolver>, LinSolDeleter>;
using MatrixPtr = std::unique_ptr<std::remove_pointer_t<SUNMatrix>, MatrixDeleter>;

// CVodeGetReturnFlagName and ERKStepGetReturnFlagName return a string the caller must free
// (SUNDIALS 6 documentation).
std::string OwnedName(char* name, int flag) {
  if (name == nullptr) return "flag " + std::to_string(flag);
  std::string text(name);
  std::free(name);
  return text;
}
std::string FlagName(int flag) {
  return OwnedName(CVodeGetReturnFlagName(flag), flag);
}
std::string ArkFlagName(int flag) {
  return OwnedName(ERKStepGetReturnFlagName(flag), flag);
}

void Check(int flag, const char* call) {
  if (flag < 0) throw std::runtime_error(std::string(call) + " failed: " + FlagName(flag));
}

template <typename T>
T CheckPtr(T ptr, const char* call) {
  if (ptr == nullptr) throw std::runtime_error(std::string(call) + " returned NULL");
  return ptr;
}

// CVODE prints its errors to stderr by default; a library must not. Keep the last message for
// the failure reason instead.
void SilentErrorHandler(int /*error_code*/, const char* /*module*/, const char* /*function*/,
                        char* message, void* user_data) {
  *static_cast<std::string*>(user_data) = message;
}

struct RhsData {
  const Plant* plant;
  const Vec2* u;
};

int Rhs(sunrealtype t, N_Vector y, N_Vector ydot, void* user_data) {
  const auto* data = static_cast<const RhsData*>(user_data);
  const Eigen::Map<const Vec8> state(N_VGetArrayPointer(y));
  Eigen::Map<Vec8> out(N_VGetArrayPointer(ydot));
  out = data->plant->Derivative(t, state, *data->u);
  // A recoverable error makes CVODE retry with a smaller step instead of integrating NaN.
  return out.allFinite() ? 0 : 1;
}

// An explicit Runge–Kutta tableau: stage i at t + c_i h from y + h Σ_j a_ij k_j; the solution
// y + h Σ b_i k_i; the error estimate h Σ e_i k_i with e = b − b̂ (b̂ the embedded solution's
// weights). FSAL: the last stage is evaluated at (t + h, y_new), a_{s−1, j} = b_j.
struct Tableau {
  int stages;
  double c[7];
  double a[7][7];
  double b[7];
  double e[7];
  bool fsal;
  bool has_estimate;
  int embedded_order;  // p̂: the step controller's exponent is 1/(p̂ + 1)
};

// Bogacki & Shampine (1989), "A 3(2) pair of Runge–Kutta formulas", Appl. Math. Lett. 2(4).
constexpr Tableau kBogackiShampine = {
    4,
    {0.0, 1.0 / 2, 3.0 / 4, 1.0},
    {{}, {1.0 / 2}, {0.0, 3.0 / 4}, {2.0 / 9, 1.0 / 3, 4.0 / 9}},
    {2.0 / 9, 1.0 / 3, 4.0 / 9, 0.0},
    // b − b̂, b̂ = (7/24, 1/4, 1/3, 1/8)
    {2.0 / 9 - 7.0 / 24, 1.0 / 3 - 1.0 / 4, 4.0 / 9 - 1.0 / 3, -1.0 / 8},
    true,
    true,
    2};

// Dormand & Prince (1980), "A family of embedded Runge–Kutta formulae", J. Comput. Appl. Math. 6.
constexpr Tableau kDormandPrince = {
    7,
    {0.0, 1.0 / 5, 3.0 / 10, 4.0 / 5, 8.0 / 9, 1.0, 1.0},
    {{},
     {1.0 / 5},
     {3.0 / 40, 9.0 / 40},
     {44.0 / 45, -56.0 / 15, 32.0 / 9},
     {19372.0 / 6561, -25360.0 / 2187, 64448.0 / 6561, -212.0 / 729},
     {9017.0 / 3168, -355.0 / 33, 46732.0 / 5247, 49.0 / 176, -5103.0 / 18656},
     {35.0 / 384, 0.0, 500.0 / 1113, 125.0 / 192, -2187.0 / 6784, 11.0 / 84}},
    {35.0 / 384, 0.0, 500.0 / 1113, 125.0 / 192, -2187.0 / 6784, 11.0 / 84, 0.0},
    // b − b̂, b̂ = (5179/57600, 0, 7571/16695, 393/640, −92097/339200, 187/2100, 1/40)
    {35.0 / 384 - 5179.0 / 57600, 0.0, 500.0 / 1113 - 7571.0 / 16695, 125.0 / 192 - 393.0 / 640,
     -2187.0 / 6784 + 92097.0 / 339200, 11.0 / 84 - 187.0 / 2100, -1.0 / 40},
    true,
    true,
    4};

// Classical RK4: no embedded estimate, not FSAL.
constexpr Tableau kClassicalRk4 = {4,
                                   {0.0, 1.0 / 2, 1.0 / 2, 1.0},
                                   {{}, {1.0 / 2}, {0.0, 1.0 / 2}, {0.0, 0.0, 1.0}},
                                   {1.0 / 6, 1.0 / 3, 1.0 / 3, 1.0 / 6},
                                   {},
                                   false,
                                   false,
                                   0};

const Tableau& TableauOf(const IntegratorSettings& s) {
  if (s.method == IntegrationMethod::kRk4) return kClassicalRk4;
  return s.tableau == ErkTableau::kDormandPrince54 ? kDormandPrince : kBogackiShampine;
}

ARKODE_ERKTableID ArkodeTable(ErkTableau t) {
  return t == ErkTableau::kDormandPrince54 ? ARKODE_DORMAND_PRINCE_7_4_5
                                           : ARKODE_BOGACKI_SHAMPINE_4_2_3;
}

int ArkRhs(sunrealtype t, N_Vector y, N_Vector ydot, void* user_data) {
  return Rhs(t, y, ydot, user_data);
}

void SilentArkErrorHandler(int /*error_code*/, const char* /*module*/, const char* /*function*/,
                           char* message, void* user_data) {
  *static_cast<std::string*>(user_data) = message;
}

}  // namespace

struct PlantIntegrator::Cvode {
  RhsData rhs_data;
  std::string last_error;
  // Declaration order = construction order; members are destroyed in reverse.
  ContextPtr context;
  VectorPtr y;
  CvodeMemPtr mem;
  NonlinSolPtr nonlinear_solver;
  MatrixPtr matrix;
  LinSolPtr linear_solver;
};

struct PlantIntegrator::Arkode {
  RhsData rhs_data;
  std::string last_error;
  ContextPtr context;
  VectorPtr y, local_error, weights;
  ArkodeMemPtr mem;
};

namespace {

ContextPtr MakeContext() {
  SUNContext ctx = nullptr;
  if (SUNContext_Create(nullptr, &ctx) != 0) throw std::runtime_error("SUNContext_Create failed");
  return ContextPtr(ctx);
}

void CheckArk(int flag, const char* call) {
  if (flag < 0) throw std::runtime_error(std::string(call) + " failed: " + ArkFlagName(flag));
}

}  // namespace

PlantIntegrator::PlantIntegrator(const Plant& plant, const IntegratorSettings& settings, double t0,
                                 const Vec8& y0)
    : plant_(plant), settings_(settings), t_(t0), y_(y0) {
  settings_.Validate();
  const auto& bp = plant_.breakpoints();
  next_breakpoint_ =
      static_cast<std::size_t>(std::upper_bound(bp.begin(), bp.end(), t0) - bp.begin());
  switch (settings_.method) {
    case IntegrationMethod::kRk4:
    case IntegrationMethod::kErk:
      return;
    case IntegrationMethod::kArkodeErk: {
      arkode_ = std::make_unique<Arkode>();
      Arkode& a = *arkode_;
      a.rhs_data = RhsData{&plant_, &u_};
      a.context = MakeContext();
      SUNContext ctx = a.context.get();
      a.y.reset(CheckPtr(N_VNew_Serial(8, ctx), "N_VNew_Serial"));
      a.local_error.reset(CheckPtr(N_VNew_Serial(8, ctx), "N_VNew_Serial"));
      a.weights.reset(CheckPtr(N_VNew_Serial(8, ctx), "N_VNew_Serial"));
      Eigen::Map<Vec8>(N_VGetArrayPointer(a.y.get())) = y_;
      a.mem.reset(CheckPtr(ERKStepCreate(ArkRhs, t0, a.y.get(), ctx), "ERKStepCreate"));
      void* mem = a.mem.get();
      CheckArk(ERKStepSetUserData(mem, &a.rhs_data), "ERKStepSetUserData");
      CheckArk(ERKStepSetErrHandlerFn(mem, SilentArkErrorHandler, &a.last_error),
               "ERKStepSetErrHandlerFn");
      CheckArk(ERKStepSStolerances(mem, settings_.relative_tolerance, settings_.absolute_tolerance),
               "ERKStepSStolerances");
      CheckArk(ERKStepSetTableNum(mem, ArkodeTable(settings_.tableau)), "ERKStepSetTableNum");
      CheckArk(ERKStepSetMaxNumSteps(mem, settings_.max_steps_per_interval),
               "ERKStepSetMaxNumSteps");
      if (settings_.max_step_s > 0.0) {
        CheckArk(ERKStepSetMaxStep(mem, settings_.max_step_s), "ERKStepSetMaxStep");
      }
      return;
    }
    case IntegrationMethod::kAdams:
    case IntegrationMethod::kBdf:
      break;
  }

  cvode_ = std::make_unique<Cvode>();
  Cvode& c = *cvode_;
  c.rhs_data = RhsData{&plant_, &u_};
  c.context = MakeContext();
  SUNContext ctx = c.context.get();
  c.y.reset(CheckPtr(N_VNew_Serial(8, ctx), "N_VNew_Serial"));
  Eigen::Map<Vec8>(N_VGetArrayPointer(c.y.get())) = y_;

  const int lmm = settings_.method == IntegrationMethod::kAdams ? CV_ADAMS : CV_BDF;
  c.mem.reset(CheckPtr(CVodeCreate(lmm, ctx), "CVodeCreate"));
  void* mem = c.mem.get();
  Check(CVodeInit(mem, Rhs, t0, c.y.get()), "CVodeInit");
  Check(CVodeSetUserData(mem, &c.rhs_data), "CVodeSetUserData");
  Check(CVodeSetErrHandlerFn(mem, SilentErrorHandler, &c.last_error), "CVodeSetErrHandlerFn");
  Check(CVodeSStolerances(mem, settings_.relative_tolerance, settings_.absolute_tolerance),
        "CVodeSStolerances");
  Check(CVodeSetMaxNumSteps(mem, settings_.max_steps_per_interval), "CVodeSetMaxNumSteps");
  if (settings_.max_step_s > 0.0)
    Check(CVodeSetMaxStep(mem, settings_.max_step_s), "CVodeSetMaxStep");
  // Both are kept by CVodeReInit, so they apply at the start and at every restart.
  if (settings_.max_order > 0) Check(CVodeSetMaxOrd(mem, settings_.max_order), "CVodeSetMaxOrd");
  if (settings_.initial_step_s > 0.0) {
    Check(CVodeSetInitStep(mem, settings_.initial_step_s), "CVodeSetInitStep");
  }
  if (settings_.method == IntegrationMethod::kAdams) {
    c.nonlinear_solver.reset(
        CheckPtr(SUNNonlinSol_FixedPoint(c.y.get(), 0, ctx), "SUNNonlinSol_FixedPoint"));
    Check(CVodeSetNonlinearSolver(mem, c.nonlinear_solver.get()), "CVodeSetNonlinearSolver");
  } else {
    c.matrix.reset(CheckPtr(SUNDenseMatrix(8, 8, ctx), "SUNDenseMatrix"));
    c.linear_solver.reset(
        CheckPtr(SUNLinSol_Dense(c.y.get(), c.matrix.get(), ctx), "SUNLinSol_Dense"));
    Check(CVodeSetLinearSolver(mem, c.linear_solver.get(), c.matrix.get()), "CVodeSetLinearSolver");
  }
}

PlantIntegrator::~PlantIntegrator() = default;

const Plant::Evaluation& PlantIntegrator::evaluation() {
  if (!eval_valid_) {
    plant_.Evaluate(t_, y_, &eval_);
    ++model_evaluations_;
    eval_valid_ = true;
  }
  return eval_;
}

IntegrationStatus PlantIntegrator::AdvanceTo(double t_next, const Vec2& u) {
  if (!(t_next > t_)) {
    return {false, "requested time " + FormatNumber(t_next) + " is not after " + FormatNumber(t_)};
  }
  if (!u.allFinite()) return {false, "input force is not finite"};
  const bool input_changed = !u_initialized_ || u != u_;
  u_ = u;
  u_initialized_ = true;
  switch (settings_.method) {
    case IntegrationMethod::kRk4:
    case IntegrationMethod::kErk:
      return AdvanceOneStep(t_next);
    case IntegrationMethod::kArkodeErk:
      eval_valid_ = false;
      return AdvanceArkode(t_next);
    case IntegrationMethod::kAdams:
    case IntegrationMethod::kBdf:
      break;
  }
  eval_valid_ = false;
  interval_start_t_ = t_;
  interval_start_y_ = y_;
  interval_start_breakpoint_ = next_breakpoint_;
  if (input_changed && settings_.reinit_on_input_change) {
    IntegrationStatus status = ReInit();
    if (!status.ok) return status;
  }
  IntegrationStatus status = AdvanceCvode(t_next);
  if (!status.ok && status.recoverable && !settings_.reinit_on_input_change) {
    // The multistep history from before the input jump can be too inconsistent for the corrector
    // at tight tolerances (a ±50 N bang-bang switch at rtol 1e-12 was seen to end in
    // CV_CONV_FAILURE). Restart the history at the start of the interval and retry once.
    t_ = interval_start_t_;
    y_ = interval_start_y_;
    next_breakpoint_ = interval_start_breakpoint_;
    status = ReInit();
    if (status.ok) status = AdvanceCvode(t_next);
    ++recovery_reinits_;
  }
  return status;
}

IntegrationStatus PlantIntegrator::ReInit() {
  // CVodeReInit zeroes CVODE's counters: bank them first so stats() covers the whole run.
  banked_ = stats();
  banked_.model_evaluations = 0;  // kept by this class, not by CVODE
  Eigen::Map<Vec8>(N_VGetArrayPointer(cvode_->y.get())) = y_;
  const int flag = CVodeReInit(cvode_->mem.get(), t_, cvode_->y.get());
  if (flag < 0) return {false, std::string("CVodeReInit: ") + FlagName(flag)};
  ++reinits_;
  return {};
}

PlantIntegrator::Segment PlantIntegrator::NextSegment(double t_next) {
  const auto& bp = plant_.breakpoints();
  // Breakpoints closer than this to a sample are merged with it: a separate solver call over a
  // few ulps would fail with CV_TOO_CLOSE, and the dynamics cannot tell the two instants apart.
  const double merge = 1e-12 * std::max(1.0, std::abs(t_next));
  while (next_breakpoint_ < bp.size() && bp[next_breakpoint_] <= t_ + merge) ++next_breakpoint_;
  if (next_breakpoint_ < bp.size() && bp[next_breakpoint_] < t_next - merge) {
    return {bp[next_breakpoint_], true};
  }
  const bool at_breakpoint =
      next_breakpoint_ < bp.size() && std::abs(bp[next_breakpoint_] - t_next) <= merge;
  return {t_next, at_breakpoint};
}

IntegrationStatus PlantIntegrator::AdvanceCvode(double t_next) {
  void* mem = cvode_->mem.get();
  N_Vector y = cvode_->y.get();
  while (t_ < t_next) {
    const Segment seg = NextSegment(t_next);
    const double stop = seg.stop;
    int flag = CVodeSetStopTime(mem, stop);
    if (flag < 0) return {false, std::string("CVodeSetStopTime: ") + FlagName(flag)};
    sunrealtype t_reached = t_;
    flag = CVode(mem, stop, y, &t_reached, CV_NORMAL);
    if (flag < 0) {
      IntegrationStatus failure{false, std::string("CVODE failed at t = ") +
                                           FormatNumber(t_reached) + ": " + FlagName(flag) + " (" +
                                           cvode_->last_error + ")"};
      failure.recoverable = flag == CV_CONV_FAILURE || flag == CV_ERR_FAILURE;
      return failure;
    }
    y_ = Eigen::Map<const Vec8>(N_VGetArrayPointer(y));
    // With a stop time CVODE returns exactly at it; snap to kill any rounding in t_reached.
    t_ = stop;
    if (!y_.allFinite()) return {false, "state became non-finite"};
    if (seg.at_breakpoint) {
      // The RHS is discontinuous at a breakpoint: restart the multistep history there.
      IntegrationStatus status = ReInit();
      if (!status.ok) return status;
    }
  }
  return {};
}

IntegrationStatus PlantIntegrator::AdvanceArkode(double t_next) {
  Arkode& a = *arkode_;
  void* mem = a.mem.get();
  N_Vector y = a.y.get();
  while (t_ < t_next) {
    const Segment seg = NextSegment(t_next);
    const double stop = seg.stop;
    // A one-step method restarts for free: reset at the input change (and after a breakpoint),
    // and offer the whole segment as the first step, so an easy sample costs one step.
    Eigen::Map<Vec8>(N_VGetArrayPointer(y)) = y_;
    int flag = ERKStepReset(mem, t_, y);
    if (flag >= 0) flag = ERKStepSetInitStep(mem, stop - t_);
    if (flag >= 0) flag = ERKStepSetStopTime(mem, stop);
    if (flag < 0) return {false, std::string("ERKStep set-up: ") + ArkFlagName(flag)};
    sunrealtype t_reached = t_;
    flag = ERKStepEvolve(mem, stop, y, &t_reached, ARK_NORMAL);
    if (flag < 0) {
      return {false, std::string("ARKODE failed at t = ") + FormatNumber(t_reached) + ": " +
                         ArkFlagName(flag) + " (" + a.last_error + ")"};
    }
    y_ = Eigen::Map<const Vec8>(N_VGetArrayPointer(y));
    t_ = stop;
    if (!y_.allFinite()) return {false, "state became non-finite"};
    // The estimate of the last step of the segment (the only one when the segment took one).
    if (ERKStepGetEstLocalErrors(mem, a.local_error.get()) >= 0 &&
        ERKStepGetErrWeights(mem, a.weights.get()) >= 0) {
      const double norm = N_VWrmsNorm(a.local_error.get(), a.weights.get());
      error_max_ = std::max(error_max_, norm);
      error_sum_ += norm;
      ++error_count_;
    }
  }
  return {};
}

double PlantIntegrator::TryStep(double h, bool end_at_breakpoint, Vec8* y_new) {
  const Tableau& tab = TableauOf(settings_);
  const double t_end = t_ + h;
  Vec8 k[7];
  k[0] = plant_.Derivative(evaluation(), y_, u_);
  ++own_rhs_;
  // Stages at one time share the ship sample (RK4's two midpoints, DP's two ends).
  double ship_t = std::numeric_limits<double>::quiet_NaN();
  ShipState ship;
  for (int i = 1; i < tab.stages; ++i) {
    Vec8 yi = y_;
    for (int j = 0; j < i; ++j) {
      if (tab.a[i][j] != 0.0) yi += (h * tab.a[i][j]) * k[j];
    }
    const bool at_end = tab.c[i] == 1.0;
    const double ti = at_end ? t_end : t_ + tab.c[i] * h;
    if (!(ti == ship_t)) {
      ship = plant_.ship().Sample(ti);
      ship_t = ti;
    }
    const bool fsal_stage = tab.fsal && i == tab.stages - 1;
    Plant::Evaluation& ev = fsal_stage ? end_eval_ : stage_eval_;
    plant_.Evaluate(ti, ship, yi, &ev);
    ++model_evaluations_;
    // A stage at the end of a segment that stops at a pulse edge sees the pulse's left limit.
    k[i] = plant_.Derivative(ev, yi, u_,
                             at_end && end_at_breakpoint ? PulseSide::kLeft : PulseSide::kRight);
    ++own_rhs_;
    if (fsal_stage) *y_new = yi;
  }
  if (!tab.fsal) {
    Vec8 increment = tab.b[0] * k[0];
    for (int i = 1; i < tab.stages; ++i) increment += tab.b[i] * k[i];
    *y_new = y_ + h * increment;
    // The end evaluation (next observation and first stage), sharing the last stage's ship
    // sample when it was at the end.
    if (ship_t == t_end) {
      plant_.Evaluate(t_end, ship, *y_new, &end_eval_);
    } else {
      plant_.Evaluate(t_end, *y_new, &end_eval_);
    }
    ++model_evaluations_;
  }
  if (!tab.has_estimate) return 0.0;
  Vec8 error = tab.e[0] * k[0];
  for (int i = 1; i < tab.stages; ++i) {
    if (tab.e[i] != 0.0) error += tab.e[i] * k[i];
  }
  error *= h;
  const Vec8 scale =
      (settings_.relative_tolerance * y_.cwiseAbs().cwiseMax(y_new->cwiseAbs())).array() +
      settings_.absolute_tolerance;
  return std::sqrt(error.cwiseQuotient(scale).squaredNorm() / 8.0);
}

IntegrationStatus PlantIntegrator::AdvanceOneStep(double t_next) {
  const Tableau& tab = TableauOf(settings_);
  const double interval = t_next - t_;
  const bool adaptive = tab.has_estimate;
  long attempts = 0;
  while (t_ < t_next) {
    const Segment seg = NextSegment(t_next);
    const double span = seg.stop - t_;
    // rk4: fixed sub-steps in proportion to the piece's share of the sample interval.
    const int fixed_steps =
        adaptive
            ? 0
            : std::max(
                  1, static_cast<int>(std::ceil(settings_.rk4_substeps * span / interval - 1e-9)));
    int fixed_done = 0;
    while (t_ < seg.stop) {
      const double remaining = seg.stop - t_;
      double h = adaptive ? (h_next_ > 0.0 ? std::min(h_next_, remaining) : remaining)
                          : span / fixed_steps;
      if (settings_.max_step_s > 0.0) h = std::min(h, settings_.max_step_s);
      // Land exactly on the stop rather than leave a sliver after it.
      const bool last = adaptive ? (h >= remaining * (1.0 - 1e-9)) : fixed_done + 1 == fixed_steps;
      if (last) h = remaining;
      if (++attempts > settings_.max_steps_per_interval) {
        return {false, "erk: more than " + std::to_string(settings_.max_steps_per_interval) +
                           " steps in the interval ending at t = " + FormatNumber(t_next)};
      }
      Vec8 y_new;
      const double err = TryStep(h, last && seg.at_breakpoint, &y_new);
      const double exponent = -1.0 / (tab.embedded_order + 1);
      if (adaptive && !(err <= 1.0)) {
        // Rejected (NaN, from a non-finite stage, included): retry with a smaller step.
        ++own_rejected_;
        h_next_ = h * (std::isfinite(err) ? std::max(0.2, 0.9 * std::pow(err, exponent)) : 0.25);
        if (h_next_ < 1e-14 * std::max(1.0, std::abs(t_))) {
          return {false, "erk: step size below " + FormatNumber(h_next_) + " s at t = " +
                             FormatNumber(t_) + " (error estimate " + FormatNumber(err) + ")"};
        }
        continue;
      }
      t_ = last ? seg.stop : t_ + h;
      y_ = y_new;
      std::swap(eval_, end_eval_);
      eval_valid_ = true;
      ++own_steps_;
      ++fixed_done;
      if (!y_.allFinite()) return {false, "state became non-finite"};
      if (adaptive) {
        error_max_ = std::max(error_max_, err);
        error_sum_ += err;
        ++error_count_;
        // A step cut short to land on the stop does not shrink the next one. Then, when h_next_
        // already holds the largest growth (5 h), the pow (~3 % of a fast run) cannot change it.
        if (!(last && h_next_ >= h * 5.0)) {
          const double growth = err > 0.0 ? std::min(5.0, 0.9 * std::pow(err, exponent)) : 5.0;
          h_next_ = last ? std::max(h_next_, h * growth) : h * growth;
        }
      }
    }
  }
  return {};
}

SolverStats PlantIntegrator::stats() const {
  SolverStats s;
  s.reinits = reinits_;
  s.recovery_reinits = recovery_reinits_;
  s.model_evaluations = model_evaluations_;
  if (error_count_ > 0) {
    s.local_error_max = error_max_;
    s.local_error_mean = error_sum_ / static_cast<double>(error_count_);
  }
  if (arkode_) {
    void* mem = arkode_->mem.get();
    long v = 0;
    if (ERKStepGetNumSteps(mem, &v) >= 0) s.steps = v;
    if (ERKStepGetNumRhsEvals(mem, &v) >= 0) s.rhs_evaluations = v;
    if (ERKStepGetNumErrTestFails(mem, &v) >= 0) s.error_test_failures = v;
    s.model_evaluations += s.rhs_evaluations;
    return s;
  }
  if (!cvode_) {
    s.steps = own_steps_;
    s.rhs_evaluations = own_rhs_;
    s.error_test_failures = own_rejected_;
    return s;
  }
  void* mem = cvode_->mem.get();
  long v = 0;
  if (CVodeGetNumSteps(mem, &v) == CV_SUCCESS) s.steps = banked_.steps + v;
  if (CVodeGetNumRhsEvals(mem, &v) == CV_SUCCESS) s.rhs_evaluations = banked_.rhs_evaluations + v;
  if (CVodeGetNumErrTestFails(mem, &v) == CV_SUCCESS) {
    s.error_test_failures = banked_.error_test_failures + v;
  }
  if (CVodeGetNumNonlinSolvIters(mem, &v) == CV_SUCCESS) {
    s.nonlinear_iterations = banked_.nonlinear_iterations + v;
  }
  if (CVodeGetNumNonlinSolvConvFails(mem, &v) == CV_SUCCESS) {
    s.nonlinear_convergence_failures = banked_.nonlinear_convergence_failures + v;
  }
  s.model_evaluations += s.rhs_evaluations;
  return s;
}

}  // namespace cranebench
