// The design code of shaped-pd (laws/shaped_pd/README.md): the input shapers of one swing mode,
// their residual vibration, the pendulum's mode from the nominal crane, and the realisation of a
// shaper on the sampled reference. Pure functions: no I/O, no allocation, no exception (the law's
// entry points are noexcept); a design that cannot be made says why through a status and a static
// text naming the field at fault.
//
// A shaper is a sequence of impulses A_i δ(t − t_i), Σ A_i = 1, t_1 = 0: the command convolved
// with it, r_s(t) = Σ A_i r(t − t_i), reaches the same end point, later by t_N. On a mode with the
// pole p = −ζω + iω√(1−ζ²) the response that remains after t_N is the unshaped one times
// S(p) e^{p t_N}, S(s) = Σ A_i e^{−s t_i}, so a shaper with S(p) = 0 leaves no vibration.
//
// The shapers, for the design mode (ω_n, ζ), ω_d = ω_n √(1−ζ²), K = exp(−ζπ/√(1−ζ²)):
//   ZV  (zero vibration):            [1, K]/(1 + K)            at [0, π/ω_d]
//   ZVD (zero vibration, derivative): [1, 2K, K²]/(1 + K)²      at [0, π/ω_d, 2π/ω_d]
//   EI  (extra-insensitive, tolerance V): for ζ = 0 exactly
//       [(1 + V)/4, (1 − V)/2, (1 + V)/4] at [0, T/2, T], T = 2π/ω_n;
//       for ζ > 0 the curve fit of the damped design, t_3 = 2π/ω_d (see DesignShaper).
// Singer & Seering, "Preshaping command inputs to reduce system vibration", ASME J. Dyn. Syst.
// Meas. Control 112 (1990) 76–82 (ZV, ZVD); Singhose, Seering & Singer, "Residual vibration
// reduction using vector diagrams to generate shaping inputs", ASME J. Mech. Design 116 (1994)
// 654–659 (EI).
#pragma once

#include <complex>

namespace cranebench::shaped_pd {

enum class ShaperKind : int { kNone = 0, kZv = 1, kZvd = 2, kEi = 3 };

// Room for the longest shaper of the design (3 impulses) and one more.
inline constexpr int kMaxImpulses = 4;

// One swing mode: natural frequency ω_n [rad/s] and damping ratio ζ in [0, 1).
struct Mode {
  double natural_frequency_radps = 0.0;
  double damping_ratio = 0.0;
};

// Impulses A_i at t_i (t_1 = 0, increasing), count of them in use.
struct ImpulseSequence {
  int count = 0;
  double amplitude[kMaxImpulses] = {};
  double time_s[kMaxImpulses] = {};
};

// The range of ζ and V over which the EI curve fit for a damped mode is accepted (DesignShaper:
// published for ζ ≤ 0.3, held here to ζ ≤ 0.2, where it was checked).
inline constexpr double kEiFitMaxDampingRatio = 0.2;
inline constexpr double kEiFitMaxTolerance = 0.15;

// The pendulum of the nominal crane, trolley acceleration as input (derivation in shaper.cpp):
//   l ü + (d/(m_p l)) u̇ + g u = s_c ä   ⇒   ω_n = √(g/l),  ζ = d/(2 m_p l² ω_n).
Mode PendulumMode(double gravity_mps2, double rope_length_m, double payload_mass_kg,
                  double swing_damping_Nmsprad);

// The shaper `kind` for `mode` (EI with the tolerable vibration V = vibration_tolerance in (0, 1)).
// kNone is the single unit impulse at 0. Returns false, *why set, when ω_n is not positive and
// finite, ζ is outside [0, 1), V outside (0, 1) for EI, or (EI, ζ > 0) ζ or V outside the curve
// fit's range.
bool DesignShaper(ShaperKind kind, const Mode& mode, double vibration_tolerance,
                  ImpulseSequence* out, const char** why);

// S(s) = Σ A_i e^{−s t_i} and its derivative S'(s) = −Σ t_i A_i e^{−s t_i}.
std::complex<double> ShaperTransfer(const ImpulseSequence& shaper, std::complex<double> s);
std::complex<double> ShaperTransferDerivative(const ImpulseSequence& shaper,
                                              std::complex<double> s);

// The percentage residual vibration (as a fraction) of the shaper on the mode (ω, ζ): the
// amplitude left after the last impulse over that of a unit impulse at 0, compared at t_N,
//   V(ω, ζ) = e^{−ζω t_N} √(C² + S²),  C = Σ A_i e^{ζω t_i} cos(ω_d t_i),
//   S = Σ A_i e^{ζω t_i} sin(ω_d t_i),  ω_d = ω √(1−ζ²).
double ResidualVibration(const ImpulseSequence& shaper, double natural_frequency_radps,
                         double damping_ratio);

// The shaper on the sampled reference: a FIR filter r_s,k = Σ_j w_j r_{k − n_j} with integer
// delays n_j (samples), at most kMaxTaps of them (ShapeSampled explains the design).
inline constexpr int kMaxTaps = 2 * kMaxImpulses;

struct SampledShaper {
  int count = 0;
  int delay[kMaxTaps] = {};
  double weight[kMaxTaps] = {};
};

// D(z) = Σ w_j z^{−n_j}.
std::complex<double> SampledTransfer(const SampledShaper& shaper, std::complex<double> z);

// The fewest samples between two impulses of a shaper that ShapeSampled accepts.
inline constexpr double kMinImpulseSpacingSamples = 4.0;

// Realises `shaper`, designed for `mode`, at the sample period T_s: each impulse at
// τ = (n + f) T_s split over the samples n and n + 1 as A(1 − f), A f (linear interpolation),
// then the least change of those weights (least squares) that makes the sampled filter exact at
// the design pole p and its conjugate:
//   D(1) = 1                             (the end point is kept: DC gain 1)
//   D(e^{p T_s}) = S(p)                  (0 for ZV, ZVD: the zero is kept in discrete time)
//   d/ds D(e^{s T_s}) at p = S'(p)       (ZVD, EI: the flatness at the design mode is kept too)
// Returns false, *why set, when two impulses are closer than kMinImpulseSpacingSamples samples
// (the design mode too fast for T_s) or T_s is not positive and finite.
bool ShapeSampled(const ImpulseSequence& shaper, ShaperKind kind, const Mode& mode,
                  double sample_period_s, SampledShaper* out, const char** why);

}  // namespace cranebench::shaped_pd
