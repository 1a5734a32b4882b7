// Analysis of the sliding dynamics (docs/design.md#controllers): the motion the surface (13) leaves to the crane once
// σ = 0 holds, linearised about the hanging equilibrium with the ship still and a constant target,
// and the inverse problem — the λ's that put those poles where the designer wants them.
//
// Derivation (from the Lagrange model of plant/crane_model.cpp, not from the paper's printed (4)).
// Ship still (φ = ψ = z = 0): p_t = [x, y, h], p_l = p_t + l r, r = [−cosθ sinδ, sinθ, −cosθ cosδ].
// To first order in (δ, θ) the payload sits at p_l ≈ [x − lδ, y + lθ, h − l]: the rope direction
// couples δ to x with a MINUS and θ to y with a PLUS. To second order in (δ, θ, rates)
//   T = ½ m_t (ẋ² + ẏ²) + ½ m_p [(ẋ − l δ̇)² + (ẏ + l θ̇)²],   V = const + ½ m_p g l (δ² + θ²)
// (the vertical payload velocity is second order, so it enters T at fourth order). Lagrange:
//   x: (m_t + m_p) ẍ − m_p l δ̈ = u_x        δ: l δ̈ =  ẍ − g δ
//   y: (m_t + m_p) ÿ + m_p l θ̈ = u_y        θ: l θ̈ = −ÿ − g θ
// so both channels decouple and read, with the coupling sign s_c = +1 (x–δ), −1 (y–θ),
//   l ü = s_c ä − g u            (a = trolley coordinate, u = swing angle).
// (The often-quoted "l δ̈ = −g δ − ẍ" has the x–δ sign of the opposite rope convention.)
//
// On σ_c = ė + λ1 e + λ2 u̇ + λ3 u = 0 with a constant target (e = a − a_d, ė = ȧ, ë = ä), in the
// Laplace domain: (s + λ1) E = −(λ2 s + λ3) U, and the pendulum gives (l s² + g) U = s_c s² E.
// Eliminating E:
//   (l s² + g)(s + λ1) + s_c s² (λ2 s + λ3) = 0
//   (l + s_c λ2) s³ + (l λ1 + s_c λ3) s² + g s + g λ1 = 0                        (*)
// x–δ: (l + λ21) s³ + (l λ11 + λ31) s² + g s + g λ11 = 0 — docs/design.md#controllers's expression, reproduced;
// y–θ: the same with λ22 → −λ22, λ32 → −λ32, the sign flip coming from the rope direction.
// The masses cancel: on σ = 0 the trolley acceleration is dictated by the surface, the input is
// eliminated. Each channel keeps 3 of its 4 states (σ = 0 removes one); the other two closed-loop
// eigenvalues of the 8-state loop are the reaching dynamics of σ (for the boundary-layer SMC with
// an exact model, σ̇ = −(K_smc/Φ) σ). The l in (*) is the TRUE rope length: once σ ≡ 0 is held,
// the motion is the real pendulum's under that constraint, whatever the controller's model
// believes (its error only decides whether σ = 0 can be held). Hence `analyze` at l = 0.2 for
// c2-uncertainty although the controllers keep 0.32.
//
// The leading coefficient l + s_c λ2 equals m_t l Γ_c, with Γ = b_a + λ2 b_u (16) at the
// equilibrium (b_a = 1/m_t, b_u = s_c/(m_t l)): it vanishes exactly when Γ is singular and every
// law of controllers/controller.hpp is undefined, so the analysis refuses it.
//
// Stability (Routh, cubic): all a_i of one sign and a2 a1 > a3 a0; for x–δ with l + λ21 > 0 this
// is λ11 > 0 and λ31 > λ11 λ21. For (37) the pair is barely damped (ζ ≈ 0.0025 in x–δ): the swing
// the surface was meant to remove is left to decay with a time constant of ~80 s.
//
// Why no λ3 helps while λ1 is large: with a3 = l + s_c λ2 fixed, c1 = g/a3 and c0 = g λ1/a3 are
// fixed too and only c2 moves with λ3. Three real decay rates r_i would need Σ 1/r_i = c1/c0 =
// 1/λ1, hence every r_i > λ1 and c1 > 3 λ1² — impossible unless a3 < g/(3 λ1²). With a pair
// −ρ ± iω and a real pole −r: c0 = r ωn², c1 = ωn² + 2ρ r, so ρ = (c1 r − c0)/(2 r²), at most
// c1²/(8 c0) = g/(8 a3 λ1), reached at r = 2λ1. For (37), x–δ: ρ ≤ 0.0174 1/s, τ ≥ 57 s (it
// has 81 s); y–θ: τ ≥ 39 s (52 s). docs/design.md#controllers's "no faster than g/(2 l λ11), τ ≥ ~14 s" is the
// looser bound ρ < ωn²/(2λ1) < c1/(2λ1) (from c1/c0 = 2ρ/ωn² + 1/r = 1/λ1), valid but 4× slack.
//
// Pole placement (--place): the monic (*) is s³ + c2 s² + c1 s + c0 with, dividing by l + s_c λ2,
//   c2 = (l λ1 + s_c λ3)/(l + s_c λ2),  c1 = g/(l + s_c λ2),  c0 = g λ1/(l + s_c λ2).
// Matching the target (s² + 2ζωn s + ωn²)(s + p):
//   c2 = 2ζωn + p,  c1 = ωn² + 2ζωn p,  c0 = ωn² p,
// three equations, three unknowns, solved in closed form (c1 > 0 always, so it always exists):
//   λ1 = c0/c1,   λ2 = s_c (g/c1 − l),   λ3 = s_c (c2 g/c1 − l λ1).
// For ωn = 4 rad/s, ζ = 0.5, p = 2 1/s, l = 0.32 m: λ1 = 4/3, λ2 = ±0.08875, λ3 = ±2.0258.
// Condition (14) asks λ3/λ2 = (c2 g − l c0)/(g − l c1) > 0. It is not automatic: a target with
// l c1 > g (roughly, poles faster than the pendulum's √(g/l)) flips the sign of λ2, while λ3
// flips only if l c0 > c2 g as well.
// PlaceSlidingPoles does not check (14); ControllerGains::Validate (and so the gain-set loader)
// does.
//
// Pure functions, no allocation, no I/O. Bad arguments throw ParameterError naming the field.
#pragma once

#include <array>
#include <complex>
#include <string_view>

#include "controllers/sliding_mode.hpp"

namespace cranebench {

enum class SwingChannel { kXDelta = 0, kYTheta = 1 };

// "x-delta", "y-theta".
std::string_view SwingChannelName(SwingChannel channel);
// s_c of (*): +1 for x–δ, −1 for y–θ (the rope direction [−cosθ sinδ, sinθ, −cosθ cosδ]).
double CouplingSign(SwingChannel channel);

// One channel's diagonal entries of (13): (λ11, λ21, λ31) or (λ12, λ22, λ32), as stored.
struct ChannelSurface {
  double lambda1 = 0.0;  // [1/s]
  double lambda2 = 0.0;  // [m/rad]
  double lambda3 = 0.0;  // [m/(rad s)]
};
ChannelSurface ChannelOf(const SlidingSurface& surface, SwingChannel channel);
void SetChannel(SwingChannel channel, const ChannelSurface& lambdas, SlidingSurface* surface);

// Coefficients of (*), highest power first: a3 s³ + a2 s² + a1 s + a0.
using CubicCoefficients = std::array<double, 4>;

// Throws ParameterError for l ≤ 0 or g ≤ 0 ("rope_length_m", "gravity_mps2").
CubicCoefficients SlidingPolynomial(const ChannelSurface& lambdas, SwingChannel channel,
                                    double rope_length_m, double gravity_mps2);

// The three roots of a3 s³ + a2 s² + a1 s + a0 (a3 ≠ 0): eigenvalues of the companion matrix
// (Eigen, real Schur form, so a complex pair comes out exactly conjugate), each refined by Newton
// steps on the polynomial itself. Sorted by real part, largest (slowest) first; a conjugate pair
// stays adjacent (its real parts are identical), positive imaginary part first.
std::array<std::complex<double>, 3> CubicRoots(const CubicCoefficients& a);

struct ChannelAnalysis {
  SwingChannel channel = SwingChannel::kXDelta;
  double rope_length_m = 0.0;
  double gravity_mps2 = 0.0;
  ChannelSurface lambdas;
  CubicCoefficients coefficients{};           // (*), a3 first
  std::array<std::complex<double>, 3> poles;  // [1/s], CubicRoots order
  // τ_i = −1/Re(p_i) [s]: positive for a decaying mode, negative (an e-folding growth time) for
  // a growing one, +inf on the imaginary axis.
  std::array<double, 3> time_constants_s{};
  bool has_oscillatory_pair = false;  // a complex-conjugate pair exists
  double natural_frequency_radps;     // ωn = |p| of the pair; NaN without a pair
  double damping_ratio;               // ζ = −Re(p)/|p| of the pair; NaN without a pair
  double slowest_time_constant_s;     // max τ_i when Hurwitz, +inf otherwise
  bool hurwitz = false;               // every pole strictly in the left half-plane
};

// Throws ParameterError for l ≤ 0, g ≤ 0, or a vanishing leading coefficient l + s_c λ2
// (field "lambda2/0" or "lambda2/1": Γ singular, the sliding dynamics lose an order).
ChannelAnalysis AnalyzeChannel(const SlidingSurface& surface, SwingChannel channel,
                               double rope_length_m, double gravity_mps2);

// Target of the placement: −ζωn ± iωn√(1−ζ²) (two real poles when ζ ≥ 1) and −p.
struct PolePlacement {
  double natural_frequency_radps = 4.0;  // ωn > 0
  double damping_ratio = 0.5;            // ζ > 0
  double real_pole_radps = 2.0;          // p > 0: the real pole sits at −p

  void Validate() const;  // ParameterError "wn", "zeta" or "pole"
};

// "wn=4,zeta=0.5,pole=2": all three keys, each once, any order, no spaces. Throws ParameterError
// naming the key ("wn", "zeta", "pole") or "place" for a malformed or unknown item.
PolePlacement ParsePolePlacement(std::string_view text);

// λ1, λ2, λ3 of one channel whose (*) has the target poles, for rope length l and gravity g.
ChannelSurface PlaceChannelPoles(const PolePlacement& target, SwingChannel channel,
                                 double rope_length_m, double gravity_mps2);
// Both channels placed at the same poles (the y–θ entries carry the sign flip).
SlidingSurface PlaceSlidingPoles(const PolePlacement& target, double rope_length_m,
                                 double gravity_mps2);

}  // namespace cranebench
