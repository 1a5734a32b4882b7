#include "shaper.hpp"

#include <cmath>
#include <numbers>

namespace cranebench::shaped_pd {
namespace {

using Complex = std::complex<double>;

bool Fail(const char** why, const char* text) {
  if (why != nullptr) *why = text;
  return false;
}

// Solves the n×n system a x = b in place (Gaussian elimination with partial pivoting), n ≤ 6.
// False when a pivot vanishes relative to the matrix's scale.
bool Solve(int n, double a[6][6], double b[6]) {
  double scale = 0.0;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) scale = std::fmax(scale, std::fabs(a[i][j]));
  }
  for (int c = 0; c < n; ++c) {
    int pivot = c;
    for (int r = c + 1; r < n; ++r) {
      if (std::fabs(a[r][c]) > std::fabs(a[pivot][c])) pivot = r;
    }
    if (!(std::fabs(a[pivot][c]) > 1e-12 * scale)) return false;
    if (pivot != c) {
      for (int j = 0; j < n; ++j) std::swap(a[c][j], a[pivot][j]);
      std::swap(b[c], b[pivot]);
    }
    for (int r = c + 1; r < n; ++r) {
      const double factor = a[r][c] / a[c][c];
      for (int j = c; j < n; ++j) a[r][j] -= factor * a[c][j];
      b[r] -= factor * b[c];
    }
  }
  for (int c = n - 1; c >= 0; --c) {
    double sum = b[c];
    for (int j = c + 1; j < n; ++j) sum -= a[c][j] * b[j];
    b[c] = sum / a[c][c];
  }
  return true;
}

}  // namespace

// The swing of one channel, from the Lagrange model of plant/crane_model.cpp with the ship still.
// The payload hangs at p_t + l r, r = [−cosθ sinδ, sinθ, −cosθ cosδ]; to second order
//   T = ½ m_t (ẋ² + ẏ²) + ½ m_p [(ẋ − l δ̇)² + (ẏ + l θ̇)²],   V = const + ½ m_p g l (δ² + θ²),
// and the model adds the swing damping as the generalised force d δ̇ on δ (d θ̇ on θ): its bias
// term n_δ += swing_damping_Nmsprad · δ̇, a viscous torque on the swing angle itself, i.e. the
// Rayleigh dissipation ½ d (δ̇² + θ̇²). The δ equation, d/dt ∂T/∂δ̇ + ∂V/∂δ + d δ̇ = 0:
//   m_p l² δ̈ − m_p l ẍ + m_p g l δ + d δ̇ = 0,
// over m_p l: l δ̈ + (d/(m_p l)) δ̇ + g δ = ẍ, and for θ the same with −ÿ (the coupling sign s_c of
// controllers/sliding_analysis.hpp). With the trolley acceleration as the input it is the damped
// oscillator δ̈ + 2ζω_n δ̇ + ω_n² δ = ẍ/l with ω_n² = g/l and 2ζω_n = d/(m_p l²).
Mode PendulumMode(double gravity_mps2, double rope_length_m, double payload_mass_kg,
                  double swing_damping_Nmsprad) {
  Mode mode;
  mode.natural_frequency_radps = std::sqrt(gravity_mps2 / rope_length_m);
  mode.damping_ratio = swing_damping_Nmsprad / (2.0 * payload_mass_kg * rope_length_m *
                                                rope_length_m * mode.natural_frequency_radps);
  return mode;
}

bool DesignShaper(ShaperKind kind, const Mode& mode, double vibration_tolerance,
                  ImpulseSequence* out, const char** why) {
  *out = ImpulseSequence{};
  if (kind == ShaperKind::kNone) {
    out->count = 1;
    out->amplitude[0] = 1.0;
    return true;
  }
  const double wn = mode.natural_frequency_radps, zeta = mode.damping_ratio;
  if (!(wn > 0.0) || !std::isfinite(wn)) {
    return Fail(why, "the design mode's natural frequency must be positive and finite");
  }
  if (!(zeta >= 0.0 && zeta < 1.0)) {
    return Fail(why, "the design mode's damping ratio must be in [0, 1) (an oscillating swing)");
  }
  const double root = std::sqrt(1.0 - zeta * zeta);
  const double wd = wn * root;
  const double half_period = std::numbers::pi / wd;
  const double k = std::exp(-zeta * std::numbers::pi / root);
  switch (kind) {
    case ShaperKind::kZv:
      out->count = 2;
      out->amplitude[0] = 1.0 / (1.0 + k);
      out->amplitude[1] = k / (1.0 + k);
      out->time_s[1] = half_period;
      return true;
    case ShaperKind::kZvd: {
      const double norm = (1.0 + k) * (1.0 + k);
      out->count = 3;
      out->amplitude[0] = 1.0 / norm;
      out->amplitude[1] = 2.0 * k / norm;
      out->amplitude[2] = k * k / norm;
      out->time_s[1] = half_period;
      out->time_s[2] = 2.0 * half_period;
      return true;
    }
    case ShaperKind::kEi: {
      const double v = vibration_tolerance;
      if (!(v > 0.0 && v < 1.0)) return Fail(why, "EI's vibration tolerance must be in (0, 1)");
      out->count = 3;
      out->time_s[2] = 2.0 * half_period;
      if (zeta == 0.0) {
        // Undamped: the symmetric sequence whose vibration V(ω) = |(1 + V)/2 cos(ωT/2) +
        // (1 − V)/2| peaks at V exactly at ω_n (cos = −1, derivative 0) and vanishes where
        // cos(ωT/2) = −(1 − V)/(1 + V), either side of ω_n.
        out->amplitude[0] = out->amplitude[2] = (1.0 + v) / 4.0;
        out->amplitude[1] = (1.0 - v) / 2.0;
        out->time_s[1] = half_period;
        return true;
      }
      // Damped: no closed form; the curve fit in ζ and V of the published design (Singhose,
      // Seering & Singer 1994; the fit's coefficients as the literature on the EI shaper and
      // motion-control firmware reproduce them), t_3 = 2π/ω_d. It is a fit, not a solution:
      // checked over ζ in [0.02, 0.2] and V in [0.02, 0.15] (tests/laws/test_shaper.cpp) it puts
      // V(ω_n) within 4 % of V, its two minima either side at most 5.5 % of V (not exact zeros),
      // and nowhere between them above 1.04 V. At ζ = 0.3, the edge of the published range, it is
      // off by 13 % (V = 0.02), so it is accepted for ζ ≤ 0.2 and V ≤ 0.15 only.
      if (zeta > kEiFitMaxDampingRatio) {
        return Fail(why, "EI for a damped mode is a curve fit, accepted for ζ ≤ 0.2");
      }
      if (v > kEiFitMaxTolerance) {
        return Fail(why, "EI for a damped mode is a curve fit, accepted for V ≤ 0.15");
      }
      const double a1 = 0.24968 + 0.24961 * v + (0.80008 + 1.23328 * v) * zeta +
                        (0.49599 + 3.17316 * v) * zeta * zeta;
      const double a3 = 0.25149 + 0.21474 * v + (-0.83249 + 1.41498 * v) * zeta +
                        (0.85181 - 4.90094 * v) * zeta * zeta;
      const double t2 = 0.4999 + (0.46159 * v + 8.57843 * v * v) * zeta +
                        (4.26169 * v - 108.644 * v * v) * zeta * zeta +
                        (1.75601 * v + 336.989 * v * v) * zeta * zeta * zeta;
      out->amplitude[0] = a1;
      out->amplitude[1] = 1.0 - a1 - a3;
      out->amplitude[2] = a3;
      out->time_s[1] = t2 * 2.0 * half_period;
      return true;
    }
    case ShaperKind::kNone:
      break;
  }
  return Fail(why, "unknown shaper");
}

Complex ShaperTransfer(const ImpulseSequence& shaper, Complex s) {
  Complex sum = 0.0;
  for (int i = 0; i < shaper.count; ++i)
    sum += shaper.amplitude[i] * std::exp(-s * shaper.time_s[i]);
  return sum;
}

Complex ShaperTransferDerivative(const ImpulseSequence& shaper, Complex s) {
  Complex sum = 0.0;
  for (int i = 0; i < shaper.count; ++i) {
    sum -= shaper.time_s[i] * shaper.amplitude[i] * std::exp(-s * shaper.time_s[i]);
  }
  return sum;
}

double ResidualVibration(const ImpulseSequence& shaper, double natural_frequency_radps,
                         double damping_ratio) {
  const double w = natural_frequency_radps, zeta = damping_ratio;
  const double wd = w * std::sqrt(1.0 - zeta * zeta);
  const double tn = shaper.count > 0 ? shaper.time_s[shaper.count - 1] : 0.0;
  double c = 0.0, s = 0.0;
  for (int i = 0; i < shaper.count; ++i) {
    // e^{−ζω t_N} folded into each term: e^{ζω (t_i − t_N)} ≤ 1 cannot overflow.
    const double decay = shaper.amplitude[i] * std::exp(zeta * w * (shaper.time_s[i] - tn));
    c += decay * std::cos(wd * shaper.time_s[i]);
    s += decay * std::sin(wd * shaper.time_s[i]);
  }
  return std::hypot(c, s);
}

Complex SampledTransfer(const SampledShaper& shaper, Complex z) {
  Complex sum = 0.0;
  for (int j = 0; j < shaper.count; ++j) {
    sum += shaper.weight[j] * std::pow(z, -static_cast<double>(shaper.delay[j]));
  }
  return sum;
}

// Why this realisation. The law sees the reference only at t_k = k T_s, and an impulse at
// τ = (n + f) T_s falls between two samples. Rounding τ to a sample moves the shaper's zero off the
// mode by up to ½ T_s in time: a residual of order ω T_s/2 (ZV: 0.3 % at 1 kHz, 3 % at 100 Hz on
// this crane), far above what the shaper promises. Splitting the impulse linearly over n and n + 1,
// A(1 − f) and A f, is second order in ω T_s but still not exact. The residual of a sampled
// command on the sampled mode (the exact ZOH discretisation of the pendulum has its pole at
// z_p = e^{p T_s}) is D(z_p) times the unshaped one, so exactness is linear equations on the
// weights of the taps n, n + 1 of each impulse:
//   D(1) = 1                          the end point is kept (DC gain 1)
//   Σ w_j n_j T_s = Σ A_i t_i         the mean delay is kept: a ramp lags by the textbook's lag
//   D(z_p) = S(p)                     2 real equations (0 for ZV, ZVD: the zero stays on the mode)
//   d/ds D(e^{s T_s}) at p = S'(p)    2 more for ZVD and EI (the flatness at the design mode)
// As many equations as taps (4 for ZV, 6 for ZVD and EI), so the weights are their unique solution:
// the linear split plus a correction of order (ω T_s)², written as the least change of the split,
// w = w0 + Cᵀ y with (C Cᵀ) y = b − C w0 (C the equations' rows), which is the same solution when
// the system is square. The textbook sequence stays what the law reports (`shaper` signal), its
// timing kept to within a sample and its zero exact. (The other road, digital shaping filters
// designed in z directly with integer delays, Murphy & Watanabe, "Digital shaping filters for
// reducing machine vibration", IEEE Trans. Robotics and Automation 8 (1992), puts the zeros at z_p
// too but moves the impulses to the sample grid and designs new amplitudes per T_s, EI included;
// the split keeps one design for every T_s and every shaper.)
bool ShapeSampled(const ImpulseSequence& shaper, ShaperKind kind, const Mode& mode,
                  double sample_period_s, SampledShaper* out, const char** why) {
  *out = SampledShaper{};
  const double ts = sample_period_s;
  if (!(ts > 0.0) || !std::isfinite(ts)) {
    return Fail(why, "the sample period must be positive and finite");
  }
  if (kind == ShaperKind::kNone || shaper.count <= 1) {
    out->count = 1;
    out->delay[0] = 0;
    out->weight[0] = 1.0;
    return true;
  }
  for (int i = 1; i < shaper.count; ++i) {
    if (!(shaper.time_s[i] - shaper.time_s[i - 1] >= kMinImpulseSpacingSamples * ts)) {
      return Fail(why,
                  "the shaper's impulses are closer than 4 samples (the design mode is too "
                  "fast for the sample period)");
    }
  }
  // The linear split; the impulses are ≥ 4 samples apart, so their taps n, n + 1 are distinct.
  for (int i = 0; i < shaper.count; ++i) {
    const double position = shaper.time_s[i] / ts;
    const double n = std::floor(position);
    const double f = position - n;
    out->delay[out->count] = static_cast<int>(n);
    out->weight[out->count++] = shaper.amplitude[i] * (1.0 - f);
    out->delay[out->count] = static_cast<int>(n) + 1;
    out->weight[out->count++] = shaper.amplitude[i] * f;
  }
  const double wn = mode.natural_frequency_radps, zeta = mode.damping_ratio;
  const Complex pole(-zeta * wn, wn * std::sqrt(1.0 - zeta * zeta));
  const bool with_derivative = kind == ShaperKind::kZvd || kind == ShaperKind::kEi;
  const int rows = with_derivative ? 6 : 4;
  // C (rows × taps) and b: DC; the mean delay; Re, Im of D(z_p); Re, Im of
  // Σ w_j (−n_j T_s) z_p^{−n_j}.
  double c[6][kMaxTaps] = {};
  double b[6] = {};
  const Complex value = ShaperTransfer(shaper, pole);
  const Complex slope = ShaperTransferDerivative(shaper, pole);
  b[0] = 1.0;
  b[1] = -ShaperTransferDerivative(shaper, 0.0).real();  // Σ A_i t_i
  b[2] = value.real();
  b[3] = value.imag();
  if (with_derivative) {
    b[4] = slope.real();
    b[5] = slope.imag();
  }
  for (int j = 0; j < out->count; ++j) {
    const double delay_s = out->delay[j] * ts;
    const Complex term = std::exp(-pole * delay_s);  // z_p^{−n_j}
    c[0][j] = 1.0;
    c[1][j] = delay_s;
    c[2][j] = term.real();
    c[3][j] = term.imag();
    if (with_derivative) {
      c[4][j] = -delay_s * term.real();
      c[5][j] = -delay_s * term.imag();
    }
  }
  double gram[6][6] = {};
  double residual[6] = {};
  for (int r = 0; r < rows; ++r) {
    residual[r] = b[r];
    for (int j = 0; j < out->count; ++j) residual[r] -= c[r][j] * out->weight[j];
    for (int q = 0; q < rows; ++q) {
      for (int j = 0; j < out->count; ++j) gram[r][q] += c[r][j] * c[q][j];
    }
  }
  if (!Solve(rows, gram, residual)) {
    return Fail(why,
                "the sampled shaper's equations are singular (the design mode is too fast "
                "for the sample period)");
  }
  for (int j = 0; j < out->count; ++j) {
    for (int r = 0; r < rows; ++r) out->weight[j] += c[r][j] * residual[r];
  }
  return true;
}

}  // namespace cranebench::shaped_pd
