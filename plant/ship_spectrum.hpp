// Irregular seas (docs/design.md#ship-motion, ship model `spectrum`): a wave spectrum synthesised
// into a finite sum of sinusoids, then each of roll, pitch and heave shaped by a second-order
// response. The result is a ShipMotion in the harmonics representation, so rates and accelerations
// are analytic.
//
// The formulas below are laid out by hand (clang-format off: its comment reflow breaks them).
// clang-format off
// Spectra, one-sided, ω in rad/s, S in m²·s/rad, ωp = 2π/Tp:
//   modified Pierson–Moskowitz (ITTC two-parameter / Bretschneider form, written with Tp):
//     S_PM(ω) = (5/16) Hs² ωp⁴ ω⁻⁵ exp(−(5/4)(ωp/ω)⁴),              ∫₀^∞ S_PM dω = Hs²/16
//   JONSWAP:
//     S_J(ω) = C(γ) S_PM(ω) γ^r,  r = exp(−(ω − ωp)² / (2 σ² ωp²)),
//              σ = 0.07 (ω ≤ ωp), 0.09 (ω > ωp),
//     C(γ) normalises ∫₀^∞ S_J dω = Hs²/16 exactly (by quadrature at construction; the
//     DNV-RP-C205 approximation 1 − 0.287 ln γ is within 2 % of it for 1 ≤ γ ≤ 7). γ = 1 is S_PM.
//
// Synthesis (random frequencies, deterministic amplitudes): N equal bins of width
// Δω = 2π (f_max − f_min)/N on [2π f_min, 2π f_max]; one frequency drawn uniformly inside each bin,
//     ω_k = 2π f_min + (k + u_k) Δω,  a_k = √(2 S(ω_k) Δω),  ε_k = 2π v_k,
//     η(t) = Σ_k a_k sin(ω_k t + ε_k)                                   (wave elevation, m)
// so E[η²] = Σ a_k²/2 ≈ ∫_{band} S dω. The random frequencies keep the record from repeating with
// period 2π/Δω. u_k, v_k ∈ [0, 1) come from std::mt19937_64(seed), drawn in the order u_0, v_0,
// u_1, v_1, …, each the top 53 bits of one raw output times 2⁻⁵³ (not
// std::uniform_real_distribution, whose algorithm differs between standard libraries): the same
// seed gives the same sea on every platform.
//
// Response of each channel to the elevation, a damped oscillator driven by η:
//     H(ω) = G ωn² / (ωn² − ω² + 2iζωnω),  ωn = 2π/Tn,
//     c(t) = Σ_k |H(ω_k)| a_k sin(ω_k t + ε_k + arg H(ω_k))            (arg H ∈ (−π, 0]: a lag)
// G is the static gain (rad/m for roll and pitch, m/m for heave), Tn the natural period, ζ the
// damping ratio. All three channels are driven by the same long-crested wave train; they differ
// only through their responses (a simplification: no heading, no separate slope excitation).
// clang-format on
#pragma once

#include <complex>
#include <concepts>
#include <cstdint>
#include <limits>
#include <optional>
#include <type_traits>
#include <vector>

#include "core/fields.hpp"
#include "plant/ship_motion.hpp"

namespace cranebench {

enum class WaveSpectrumKind { kJonswap, kPiersonMoskowitz };

inline constexpr FieldChoice kWaveSpectrumKindNames[] = {
    {"jonswap", static_cast<int>(WaveSpectrumKind::kJonswap)},
    {"pierson-moskowitz", static_cast<int>(WaveSpectrumKind::kPiersonMoskowitz)}};

struct WaveSpectrumSettings {
  WaveSpectrumKind kind = WaveSpectrumKind::kJonswap;
  // Defaults: sea state 3 (WMO Hs 0.5–1.25 m; NATO mean Hs 0.88 m, most probable Tp 7.5 s).
  double significant_height_m = 0.88;  // Hs
  double peak_period_s = 7.5;          // Tp
  double peak_enhancement = 3.3;       // γ (JONSWAP only), ≥ 1
  int components = 200;                // N bins
  // Band; NaN = the default 0.5 f_p and 5 f_p, which hold 99.8 % of m0 for S_PM (more for
  // JONSWAP): the energy above ω is m0 (1 − exp(−(5/4)(ωp/ω)⁴)).
  double min_frequency_hz = std::numeric_limits<double>::quiet_NaN();
  double max_frequency_hz = std::numeric_limits<double>::quiet_NaN();
  std::uint64_t seed = 1;

  double band_min_hz() const;  // the resolved band
  double band_max_hz() const;
  // ParameterError naming the field (e.g. "hs_m"): the table's ranges, then the band's order.
  void Validate() const;
};

// The keys of "ship/spectrum" (core/fields.hpp). γ applies to JONSWAP only (the reader refuses it
// for Pierson–Moskowitz, whose γ is 1).
template <class Self, class Visitor>
requires std::same_as<std::remove_const_t<Self>, WaveSpectrumSettings>
void VisitFields(Self& s, Visitor&& visit) {
  visit(
      Field("type",
            "the spectrum: JONSWAP, or the modified (ITTC two-parameter) Pierson–Moskowitz with Tp")
          .Names(kWaveSpectrumKindNames),
      s.kind);
  visit(Field("hs_m", "significant wave height Hs (WMO sea state 3: 0.5–1.25 m)")
            .Unit("m")
            .Range(Positive())
            .ThenRange(AtMost(30.0, "m (beyond any recorded sea)")),
        s.significant_height_m);
  visit(Field("tp_s", "peak period Tp")
            .Unit("s")
            .Range(Positive())
            .ThenRange(AtMost(60.0, "s (swell at most ~25 s)")),
        s.peak_period_s);
  visit(Field("gamma", "JONSWAP peak enhancement γ, refused with pierson-moskowitz")
            .Unit("-")
            .Range(InRange(1.0, 20.0, "(JONSWAP mean 3.3)")),
        s.peak_enhancement);
  visit(Field("components", "N, the frequency bins of the synthesis")
            .Unit("-")
            .Range(InRange(1, 10000)),
        s.components);
  visit(Field("min_frequency_hz", "lower band edge")
            .Unit("Hz")
            .Range(NanAllowed(Finite()))
            .ThenRange(NanAllowed(NonNegative()))
            .WhenAbsent("0.5 f_p"),
        s.min_frequency_hz);
  visit(Field("max_frequency_hz", "upper band edge, above min_frequency_hz")
            .Unit("Hz")
            .Range(NanAllowed(Finite()))
            .ThenRange(AtMost(1000.0, "Hz (the controller samples at 1 kHz)"))
            .ValidatedRange(Positive())
            .WhenAbsent("5 f_p"),
        s.max_frequency_hz);
  visit(Field("seed",
              "the generator of the bin frequencies and phases (>= 0): the same seed gives the "
              "same sea on every platform")
            .Unit("-"),
        s.seed);
}

class WaveSpectrum {
 public:
  explicit WaveSpectrum(const WaveSpectrumSettings& settings);  // validates

  double Density(double omega_radps) const;  // S(ω) [m²·s/rad]
  double ZerothMoment() const;               // m0 = Hs²/16 [m²]
  // ∫_{ω0}^{ω1} S dω by composite Simpson on 20000 panels (tests, band checks).
  double Integral(double omega0, double omega1) const;
  double normalisation() const { return normalisation_; }  // C(γ); 1 for Pierson–Moskowitz

 private:
  WaveSpectrumSettings settings_;
  double peak_omega_;
  double normalisation_ = 1.0;
};

// The elevation η(t) as harmonics (amplitude in m), in bin order.
std::vector<Harmonic> SynthesizeWaveElevation(const WaveSpectrumSettings& settings);

struct SecondOrderResponse {
  double natural_period_s = 10.0;  // Tn
  double damping_ratio = 0.1;      // ζ > 0
  double gain = 0.0;               // G: rad/m (roll, pitch) or m/m (heave)

  std::complex<double> At(double omega_radps) const;  // H(ω)
  // ParameterError: "natural_period_s", "damping_ratio" (the table), "gain" (finite).
  void Validate() const;
};

// The keys of a response ("ship/roll", …; core/fields.hpp). The gain is not listed: its key and
// unit depend on the channel (gain_deg_per_m, gain_m_per_m).
template <class Self, class Visitor>
requires std::same_as<std::remove_const_t<Self>, SecondOrderResponse>
void VisitFields(Self& s, Visitor&& visit) {
  visit(Field("natural_period_s", "Tn")
            .Unit("s")
            .Range(Positive())
            .ThenRange(AtMost(1000.0, "s"))
            .Required(),
        s.natural_period_s);
  visit(Field("damping_ratio", "ζ").Unit("-").Range(Positive()).ThenRange(AtMost(10.0)).Required(),
        s.damping_ratio);
}

// c(t) = Σ |H(ω_k)| a_k sin(ω_k t + ε_k + arg H(ω_k)), offset 0.
MotionChannel ShapeResponse(const std::vector<Harmonic>& elevation,
                            const SecondOrderResponse& response);

// The ship motion of a spectrum; an absent response leaves its channel still.
ShipMotion ShipMotionFromSpectrum(const WaveSpectrumSettings& settings,
                                  const std::optional<SecondOrderResponse>& roll,
                                  const std::optional<SecondOrderResponse>& pitch,
                                  const std::optional<SecondOrderResponse>& heave);

}  // namespace cranebench
