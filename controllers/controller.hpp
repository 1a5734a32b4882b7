// The control laws of the paper and the passive baseline (docs/design.md#controllers), sampled at
// T_s with a zero-order hold. A controller is immutable validated gains (ControllerGains) plus a
// small per-run memory (ControllerMemory); ControllerStep is a pure function of (gains, memory,
// measurement, reference): no heap allocation, no I/O, no virtual calls, safe on any thread.
//
//   ngo-hong-smc (38)–(39):   u = −Γ⁻¹Ψ − Γ⁻¹ K_smc sat(σ/Φ)         (sgn replaced by sat, as the
//                                                                   paper did; Φ per axis)
//   zhu-khayati-asmc (17), (18), (20):
//                             u = u_eq − K σ/‖σ‖  (u = u_eq when σ = 0),  u_eq = −Γ⁻¹Ψ
//   proposed-asmc (17), (18), (21)–(22):
//                             u = −Γ⁻¹Ψ̂ − K σ/‖σ‖,  Ψ̂ = Ψ + 2κ∫σ dt
//     (21) reads ė_Ψ = −2κσ with e_Ψ = Ψ − Ψ̂ and e_Ψ(0) = 0, hence Ψ̂ = Ψ − e_Ψ = Ψ + 2κ∫σ.
//   adaptation (18), explicit Euler at T_s:
//                             K̇* = α‖σ‖ sgn(‖σ‖ − ε),  K = K* + β(e^{‖σ‖} − 1),  ε = c_ε T_s K
//                             (37): K*(0) = 0.1, α = 3, β = 5, c_ε = 4.
//   passive:                  u = 0.
//
// Options (docs/design.md#controllers), literal paper by default where the paper is explicit:
//   k_star_min:       floor on K* (Plestan's μ); −∞ = unbounded (paper), 0 in `paper-saturated`
//   exp_sigma_cap:    cap on the ‖σ‖ inside e^{‖σ‖}; +∞ = literal
//   include_reference_acceleration: −q̈_a,d in Ψ (default on; the paper's (11) drops it)
//   anti_windup:      freeze ∫σ while the actuator saturates (proposed law; default off)
//   force_limit_N:    per-axis actuator limit |u_i| ≤ u_max applied to the plant input (+∞ = none)
//   delay_samples:    whole-sample actuator delay (applied by the closed loop)
#pragma once

#include <initializer_list>
#include <limits>
#include <string_view>

#include "controllers/law_table.hpp"
#include "controllers/reference.hpp"
#include "controllers/sliding_mode.hpp"
#include "core/fields.hpp"
#include "plant/crane_parameters.hpp"

namespace cranebench {

// The set of built-in `laws` as a FieldSpec::laws mask (bit law.index()).
constexpr LawMask LawBits(std::initializer_list<ControlLaw> laws) {
  LawMask mask = 0;
  for (ControlLaw law : laws) mask |= LawMask{1} << law.index();
  return mask;
}
// Every law, the loaded ones included: the actuator's keys, which the closed loop applies to any
// law's command.
inline constexpr LawMask kEveryLaw = ~LawMask{0};
constexpr bool UsesField(const FieldSpec& spec, ControlLaw law) {
  return law.built_in() ? (spec.laws & LawBits({law})) != 0 : spec.laws == kEveryLaw;
}

// The laws of the sliding surface (13) and of Ψ: all but passive.
inline constexpr LawMask kSlidingLaws =
    LawBits({ControlLaw::kNgoHongSmc, ControlLaw::kZhuKhayatiAsmc, ControlLaw::kProposedAsmc});
inline constexpr LawMask kAdaptiveLaws =
    LawBits({ControlLaw::kZhuKhayatiAsmc, ControlLaw::kProposedAsmc});

// The sliding surface's gains, keys of a gain set (core/fields.hpp). (14) is checked by
// ControllerGains::Validate: λ1i > 0 here, the sign of λ3i/λ2i between fields.
template <class Self, class Visitor>
requires std::same_as<std::remove_const_t<Self>, SlidingSurface>
void VisitFields(Self& s, Visitor&& visit) {
  visit(Field("lambda1", "λ11, λ12 of (13), on the trolley tracking error (condition (14): > 0)")
            .Unit("1/s")
            .Range(Positive())
            .Laws(kSlidingLaws)
            .Tunable(),
        s.lambda1);
  visit(Field("lambda2", "λ21, λ22 of (13), on the swing rates (condition (14): the sign of λ3)")
            .Unit("m/rad")
            .Range(Finite())
            .Laws(kSlidingLaws)
            .Tunable(),
        s.lambda2);
  visit(Field("lambda3", "λ31, λ32 of (13), on the swing angles (condition (14): λ3i/λ2i > 0)")
            .Unit("m/(rad·s)")
            .Range(Finite())
            .Laws(kSlidingLaws)
            .Tunable(),
        s.lambda3);
}

struct ControllerGains {
  CraneParameters nominal;  // what the controller believes (paper: 3 kg, 0.73 kg, 0.32 m, 0.9 m)
  double sample_period_s = 1e-3;
  SlidingSurface surface;
  bool include_reference_acceleration = true;

  // Ngo–Hong SMC (38)–(39)
  Vec2 k_smc_N = Vec2(80.0, 150.0);
  Vec2 boundary_layer =
      Vec2(0.5, 0.5);  // Φ: not given in the paper (docs/design.md#controllers default)

  // Adaptive switching gain (18), (37)
  double k_star_initial_N = 0.1;
  double alpha = 3.0;
  double beta_N = 5.0;
  double epsilon_factor = 4.0;  // ε = epsilon_factor · T_s · K
  double k_star_min_N = -std::numeric_limits<double>::infinity();
  double exp_sigma_cap = std::numeric_limits<double>::infinity();

  // Proposed adaptive equivalent control (21)–(22)
  Vec2 kappa = Vec2(4.0, 1.5);
  bool anti_windup = false;

  // Actuator (applied to every law by the closed loop; the anti-windup needs the limit too)
  double force_limit_N = std::numeric_limits<double>::infinity();
  int delay_samples = 0;

  // ParameterError naming the field: the nominal parameters, T_s, the table's ranges
  // (VisitFields), then the rules between fields: (14) and the K*(0) floor.
  void Validate() const;
};

// T_s, a key of the scenario's "simulation" (not of a gain set: every law of a scenario samples
// alike).
inline constexpr FieldSpec kSamplePeriodField =
    Field("sample_period_s",
          "T_s, the controllers' sample period (zero-order hold); at most duration_s")
        .Unit("s")
        .Range(Positive());

// The keys of a gain set, in the order the reader reads them (core/fields.hpp). `nominal` and
// `sample_period_s` are the scenario's, not a gain set's: not listed.
template <class Self, class Visitor>
requires std::same_as<std::remove_const_t<Self>, ControllerGains>
void VisitFields(Self& g, Visitor&& visit) {
  VisitFields(g.surface, visit);
  visit(Field("include_reference_acceleration", "−q̈_a,d in Ψ (the paper's (11) drops it)")
            .Laws(kSlidingLaws),
        g.include_reference_acceleration);
  visit(Field("k_smc_N", "K_smc of the Ngo–Hong SMC (39), per axis")
            .Unit("m/s² (it multiplies Γ⁻¹, despite the _N)")
            .Range(NonNegative())
            .Laws(LawBits({ControlLaw::kNgoHongSmc}))
            .Tunable(),
        g.k_smc_N);
  visit(Field("boundary_layer", "Φ of sat(σ/Φ) in the Ngo–Hong SMC, per axis (not in the paper)")
            .Unit("m/s")
            .Range(Positive())
            .Laws(LawBits({ControlLaw::kNgoHongSmc}))
            .Tunable(),
        g.boundary_layer);
  visit(Field("k_star_initial_N", "K*(0) of the adaptation (18), (37)")
            .Unit("N")
            .Range(Finite())
            .Laws(kAdaptiveLaws)
            .Tunable(),
        g.k_star_initial_N);
  visit(Field("alpha", "α, the adaptation rate of K* (18)")
            .Unit("N/m (N/s per m/s)")
            .Range(Positive())
            .Laws(kAdaptiveLaws)
            .Tunable(),
        g.alpha);
  visit(Field("beta_N", "β of K = K* + β(e^‖σ‖ − 1) (18)")
            .Unit("N")
            .Range(Positive())
            .Laws(kAdaptiveLaws)
            .Tunable(),
        g.beta_N);
  visit(Field("epsilon_factor", "c_ε of ε = c_ε T_s K (18)")
            .Unit("1/kg")
            .Range(Positive())
            .Laws(kAdaptiveLaws)
            .Tunable(),
        g.epsilon_factor);
  visit(Field("k_star_min_N", "floor on K* (Plestan's μ)")
            .Unit("N")
            .Range(NotPlusInfinity())
            .WhenAbsent("unbounded (the paper)")
            .Laws(kAdaptiveLaws)
            .Tunable(),
        g.k_star_min_N);
  visit(Field("exp_sigma_cap", "cap on the ‖σ‖ inside e^‖σ‖ (18)")
            .Unit("‖σ‖ as a number")
            .Range(PositiveOrInfinity("(inf = no cap)"))
            .WhenAbsent("no cap (the literal e^‖σ‖)")
            .Laws(kAdaptiveLaws)
            .Tunable(),
        g.exp_sigma_cap);
  visit(Field("kappa", "κ of the proposed adaptive equivalent control (21)–(22), per axis")
            .Unit("1/s²")
            .Range(NonNegative())
            .Laws(LawBits({ControlLaw::kProposedAsmc}))
            .Tunable(),
        g.kappa);
  visit(Field("anti_windup", "freeze ∫σ while the actuator saturates (proposed law)")
            .Laws(LawBits({ControlLaw::kProposedAsmc})),
        g.anti_windup);
  visit(Field("force_limit_N", "per-axis actuator limit |u_i| ≤ u_max on the plant input")
            .Unit("N")
            .Range(PositiveOrInfinity("(inf = no limit)"))
            .WhenAbsent("no limit")
            .Laws(kEveryLaw)
            .NotTunable("is the actuator's limit, the same for every law"),
        g.force_limit_N);
  visit(Field("delay_samples", "whole-sample actuator delay (applied by the closed loop)")
            .Unit("samples")
            .Range(InRange(0, 10000))
            .Laws(kEveryLaw)
            .NotTunable("is the actuator's delay, the same for every law"),
        g.delay_samples);
}

struct ControllerMemory {
  double k_star_N = 0.1;
  Vec2 sigma_integral = Vec2::Zero();  // ∫σ dt
};

ControllerMemory InitialMemory(const ControllerGains& gains);

// Every internal signal of one step, for tracing. Laws leave the signals they do not have at 0
// (passive: all zero).
struct ControlOutput {
  Vec2 u_cmd = Vec2::Zero();  // commanded force, before the actuator limit
  Vec2 u_eq = Vec2::Zero();
  Vec2 u_sw = Vec2::Zero();
  Vec2 sigma = Vec2::Zero();
  Vec2 psi = Vec2::Zero();
  Vec2 psi_hat = Vec2::Zero();
  double k_N = 0.0;       // K
  double k_star_N = 0.0;  // K* used at this step
  double epsilon = 0.0;   // ε
};

// One control step at a sample instant: computes the output and advances the memory to the next
// sample; the step of the law's row in the law table (controllers/law_table.hpp).
// `angles`, when given, must be ComputeCraneAngles(measurement.q, measurement.ship) bit for bit
// (the closed loop passes the plant's own when the measured angles are the true ones): the law's
// model then skips its four sines and cosines, and the output is the same.
inline ControlOutput ControllerStep(ControlLaw law, const ControllerGains& gains,
                                    ControllerMemory* memory, const Measurement& measurement,
                                    const ReferenceSample& reference,
                                    const CraneAngles* angles = nullptr) {
  return LawOf(law).step(gains, memory, measurement, reference, angles);
}

// The steps of the law table, one per law (the equations at the top of this file), each a
// LawStep (controllers/law_table.hpp).
LawStepSignature PassiveStep;
LawStepSignature NgoHongSmcStep;
LawStepSignature ZhuKhayatiAsmcStep;
LawStepSignature ProposedAsmcStep;

// Per-axis saturation |u_i| ≤ limit.
inline Vec2 SaturateForce(const Vec2& u, double limit) {
  return u.cwiseMax(-limit).cwiseMin(limit);
}

}  // namespace cranebench
