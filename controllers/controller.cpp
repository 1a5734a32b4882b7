#include "controllers/controller.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <string>

#include "core/error.hpp"
#include "core/format.hpp"

namespace cranebench {

void ControllerGains::Validate() const {
  try {
    nominal.Validate();
  } catch (const ParameterError& e) {
    throw ParameterError("nominal/" + e.field(), e.reason());
  }
  CheckFieldValue(kSamplePeriodField, std::string(kSamplePeriodField.key), sample_period_s);
  CheckFieldRanges(*this);
  for (int i = 0; i < 2; ++i) {
    const std::string axis = "/" + std::to_string(i);
    if (surface.lambda2[i] != 0.0 && !(surface.lambda3[i] / surface.lambda2[i] > 0.0)) {
      // (14): λ3i/λ2i > 0. A zero λ2i is allowed (then the surface ignores the swing rate).
      throw ParameterError("lambda3" + axis, "must have the sign of lambda2" + axis +
                                                 " (condition (14)), got " +
                                                 FormatNumber(surface.lambda3[i]));
    }
  }
  if (k_star_initial_N < k_star_min_N) {
    throw ParameterError("k_star_initial_N", "must be >= k_star_min_N (" +
                                                 FormatNumber(k_star_min_N) + "), got " +
                                                 FormatNumber(k_star_initial_N));
  }
}

ControllerMemory InitialMemory(const ControllerGains& gains) {
  ControllerMemory m;
  m.k_star_N = gains.k_star_initial_N;
  m.sigma_integral = Vec2::Zero();
  return m;
}

namespace {

// (18): K from the current K* and ‖σ‖; ε = c_ε T_s K; then K* advanced by explicit Euler.
void AdaptSwitchingGain(const ControllerGains& g, ControllerMemory* mem, double sigma_norm,
                        ControlOutput* out) {
  const double k_star = mem->k_star_N;
  const double exponent = std::min(sigma_norm, g.exp_sigma_cap);
  out->k_star_N = k_star;
  out->k_N = k_star + g.beta_N * std::expm1(exponent);
  out->epsilon = g.epsilon_factor * g.sample_period_s * out->k_N;
  const double direction =
      sigma_norm > out->epsilon ? 1.0 : (sigma_norm < out->epsilon ? -1.0 : 0.0);
  mem->k_star_N =
      std::max(g.k_star_min_N, k_star + g.sample_period_s * g.alpha * sigma_norm * direction);
}

// Unit-vector switching term of (17): −K σ/‖σ‖, zero at σ = 0.
Vec2 UnitVectorSwitching(const Vec2& sigma, double sigma_norm, double k) {
  if (sigma_norm == 0.0) return Vec2::Zero();
  return -(k / sigma_norm) * sigma;
}

Vec2 Saturation(const Vec2& v) {
  return v.cwiseMax(-1.0).cwiseMin(1.0);
}

// What the three sliding-mode laws share at a sample: σ, Ψ, Γ⁻¹ of (13), (16) from the nominal
// model, with out.sigma, out.psi and out.psi_hat (= Ψ unless the law adapts it) filled in.
struct SlidingStep {
  SlidingTerms terms;
  Mat2 gamma_inv;
  double sigma_norm;
};

SlidingStep PrepareSlidingStep(const ControllerGains& g, const Measurement& m,
                               const ReferenceSample& ref, const CraneAngles* angles,
                               ControlOutput* out) {
  CraneModel model;
  if (angles != nullptr) {
    ComputeCraneModel(g.nominal, m.q, m.qd, m.ship, *angles, &model);
  } else {
    ComputeCraneModel(g.nominal, m.q, m.qd, m.ship, &model);
  }
  const DecoupledModel decoupled = Decouple(model);
  SlidingStep s;
  s.terms = ComputeSlidingTerms(decoupled, g.surface, m, ref, g.include_reference_acceleration);
  // Γ is 2×2: its closed-form inverse is exact to rounding and far cheaper than a pivoted LU.
  s.gamma_inv = s.terms.gamma.inverse();
  s.sigma_norm = s.terms.sigma.norm();
  out->sigma = s.terms.sigma;
  out->psi = s.terms.psi;
  out->psi_hat = s.terms.psi;
  return s;
}

// What both ASMCs do with their Ψ̂ (out->psi_hat), (17)–(18): K adapted,
// u = −Γ⁻¹Ψ̂ − K σ/‖σ‖.
void AdaptiveSwitchingControl(const ControllerGains& g, ControllerMemory* mem, const SlidingStep& s,
                              ControlOutput* out) {
  AdaptSwitchingGain(g, mem, s.sigma_norm, out);
  out->u_eq = -s.gamma_inv * out->psi_hat;
  out->u_sw = UnitVectorSwitching(s.terms.sigma, s.sigma_norm, out->k_N);
  out->u_cmd = out->u_eq + out->u_sw;
}

}  // namespace

ControlOutput PassiveStep(const ControllerGains&, ControllerMemory*, const Measurement&,
                          const ReferenceSample&, const CraneAngles*) {
  return ControlOutput{};
}

ControlOutput NgoHongSmcStep(const ControllerGains& g, ControllerMemory*, const Measurement& m,
                             const ReferenceSample& ref, const CraneAngles* angles) {
  ControlOutput out;
  const SlidingStep s = PrepareSlidingStep(g, m, ref, angles, &out);
  // (38) with sgn → sat(σ/Φ), (39)
  out.u_eq = -s.gamma_inv * s.terms.psi;
  out.u_sw = -s.gamma_inv *
             g.k_smc_N.cwiseProduct(Saturation(s.terms.sigma.cwiseQuotient(g.boundary_layer)));
  out.u_cmd = out.u_eq + out.u_sw;
  return out;
}

ControlOutput ZhuKhayatiAsmcStep(const ControllerGains& g, ControllerMemory* mem,
                                 const Measurement& m, const ReferenceSample& ref,
                                 const CraneAngles* angles) {
  // (17), (18), (20): Ψ̂ = Ψ.
  ControlOutput out;
  const SlidingStep s = PrepareSlidingStep(g, m, ref, angles, &out);
  AdaptiveSwitchingControl(g, mem, s, &out);
  return out;
}

ControlOutput ProposedAsmcStep(const ControllerGains& g, ControllerMemory* mem,
                               const Measurement& m, const ReferenceSample& ref,
                               const CraneAngles* angles) {
  ControlOutput out;
  const SlidingStep s = PrepareSlidingStep(g, m, ref, angles, &out);
  // (21)–(22): Ψ̂ = Ψ + 2κ∫σ dt, with ∫σ up to the previous sample (explicit Euler).
  out.psi_hat = s.terms.psi + 2.0 * g.kappa.cwiseProduct(mem->sigma_integral);
  AdaptiveSwitchingControl(g, mem, s, &out);
  const bool saturated = (out.u_cmd.cwiseAbs().array() > g.force_limit_N).any();
  if (!(g.anti_windup && saturated)) mem->sigma_integral += g.sample_period_s * s.terms.sigma;
  return out;
}

}  // namespace cranebench
