#include "controllers/controller.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <string>

#include "core/error.hpp"
#include "core/format.hpp"

namespace cranebench {

std::string_view ControlLawName(ControlLaw law) {
  switch (law) {
    case ControlLaw::kPassive:
      return "passive";
    case ControlLaw::kNgoHongSmc:
      return "ngo-hong-smc";
    case ControlLaw::kZhuKhayatiAsmc:
      return "zhu-khayati-asmc";
    case ControlLaw::kProposedAsmc:
      return "proposed-asmc";
  }
  return "unknown";
}

namespace {
// Every law, in the order the messages list them.
constexpr ControlLaw kControlLaws[] = {ControlLaw::kProposedAsmc, ControlLaw::kZhuKhayatiAsmc,
                                       ControlLaw::kNgoHongSmc, ControlLaw::kPassive};
}  // namespace

bool ParseControlLaw(std::string_view name, ControlLaw* law) {
  for (ControlLaw l : kControlLaws) {
    if (ControlLawName(l) == name) {
      *law = l;
      return true;
    }
  }
  return false;
}

bool HasAdaptiveGain(ControlLaw law) {
  return law == ControlLaw::kZhuKhayatiAsmc || law == ControlLaw::kProposedAsmc;
}

std::string UnknownControllerReason(std::string_view name) {
  std::string known;
  for (ControlLaw l : kControlLaws)
    known += (known.empty() ? "" : ", ") + std::string(ControlLawName(l));
  return "unknown controller '" + std::string(name) + "' (known: " + known + ")";
}

std::string RepeatedControllerReason(std::string_view name) {
  return "controller '" + std::string(name) + "' listed twice";
}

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

}  // namespace

ControlOutput ControllerStep(ControlLaw law, const ControllerGains& g, ControllerMemory* mem,
                             const Measurement& m, const ReferenceSample& ref,
                             const CraneAngles* angles) {
  ControlOutput out;
  if (law == ControlLaw::kPassive) return out;

  CraneModel model;
  if (angles != nullptr) {
    ComputeCraneModel(g.nominal, m.q, m.qd, m.ship, *angles, &model);
  } else {
    ComputeCraneModel(g.nominal, m.q, m.qd, m.ship, &model);
  }
  const DecoupledModel decoupled = Decouple(model);
  const SlidingTerms terms =
      ComputeSlidingTerms(decoupled, g.surface, m, ref, g.include_reference_acceleration);
  // Γ is 2×2: its closed-form inverse is exact to rounding and far cheaper than a pivoted LU.
  const Mat2 gamma_inv = terms.gamma.inverse();
  out.sigma = terms.sigma;
  out.psi = terms.psi;
  out.psi_hat = terms.psi;
  const double sigma_norm = terms.sigma.norm();

  switch (law) {
    case ControlLaw::kNgoHongSmc:
      // (38) with sgn → sat(σ/Φ), (39)
      out.u_eq = -gamma_inv * terms.psi;
      out.u_sw = -gamma_inv *
                 g.k_smc_N.cwiseProduct(Saturation(terms.sigma.cwiseQuotient(g.boundary_layer)));
      break;
    case ControlLaw::kZhuKhayatiAsmc:
      // (17), (18), (20)
      AdaptSwitchingGain(g, mem, sigma_norm, &out);
      out.u_eq = -gamma_inv * terms.psi;
      out.u_sw = UnitVectorSwitching(terms.sigma, sigma_norm, out.k_N);
      break;
    case ControlLaw::kProposedAsmc: {
      // (21)–(22): Ψ̂ = Ψ + 2κ∫σ dt, with ∫σ up to the previous sample (explicit Euler).
      AdaptSwitchingGain(g, mem, sigma_norm, &out);
      out.psi_hat = terms.psi + 2.0 * g.kappa.cwiseProduct(mem->sigma_integral);
      out.u_eq = -gamma_inv * out.psi_hat;
      out.u_sw = UnitVectorSwitching(terms.sigma, sigma_norm, out.k_N);
      const Vec2 u = out.u_eq + out.u_sw;
      const bool saturated = (u.cwiseAbs().array() > g.force_limit_N).any();
      if (!(g.anti_windup && saturated)) mem->sigma_integral += g.sample_period_s * terms.sigma;
      break;
    }
    case ControlLaw::kPassive:
      break;
  }
  out.u_cmd = out.u_eq + out.u_sw;
  return out;
}

}  // namespace cranebench
