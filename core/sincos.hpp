// sin and cos of one angle together, for the per-sample hot path (the crane model needs four
// pairs, the Sea State 3 ship four more, at every RHS evaluation).
//
//   x = k π/2 + r,  |r| ≤ π/4,  k = round(2x/π)
//   r from a two-part Cody–Waite reduction: π/2 = P1 + P1t, P1 with 33 significant bits, so
//   k·P1 and x − k·P1 are exact for |k| < 2^20 (|x| < 1e5 here);
//   sin r = r − r³/3! + … − r¹⁵/15!,  cos r = 1 − r²/2! + … + r¹⁶/16! (Taylor: the first omitted
//   terms, r¹⁷/17! and r¹⁸/18! at r = π/4, are 4.6e-17 and 2.0e-18, below half an ulp);
//   the quadrant k mod 4 swaps and negates them.
// Error: at most 1 ulp from the C library's value (tests/core/test_sincos.cpp checks 1e6 random
// angles against the C library). |x| ≥ 1e5, infinities and NaN go to the C library.
// About a third of the C library's sin + cos here, and both are computed inline.
// The sin and cos polynomials have the same shape (Horner in r² over 7 coefficients), so with SSE2
// (every x86-64) they run as the two lanes of one register: each lane does exactly the scalar
// operations in the same order (no FMA, no reassociation), so the results are the same bits as
// SinCosScalar's (tests/core/test_sincos.cpp checks it) with half the instructions.
#pragma once

#include <cmath>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace cranebench {

struct SinCosPair {
  double sin, cos;
};

namespace sincos_detail {

constexpr double kTwoOverPi = 6.36619772367581382433e-01;
constexpr double kP1 = 1.57079632673412561417e+00;   // π/2, first 33 bits
constexpr double kP1t = 6.07710050650619224932e-11;  // π/2 − kP1
constexpr double kRound = 6755399441055744.0;        // 1.5 · 2^52: adding it rounds to integer

// sin r = r + r·r²·S(r²), cos r = w + ((1 − w) − r²/2) + r⁴·C(r²) with w = 1 − r²/2 (this adds
// back the low bits of r²/2 that 1 − r²/2 loses); S and C by Horner from the highest term.
constexpr double kS[7] = {-1.0 / 6,        1.0 / 120,        -1.0 / 5040,         1.0 / 362880,
                          -1.0 / 39916800, 1.0 / 6227020800, -1.0 / 1307674368000};
constexpr double kC[7] = {1.0 / 24,        -1.0 / 720,         1.0 / 40320,         -1.0 / 3628800,
                          1.0 / 479001600, -1.0 / 87178291200, 1.0 / 20922789888000};

// The quadrant k mod 4 swaps and negates.
inline SinCosPair Quadrant(double k, double s, double c) {
  switch (static_cast<long>(k) & 3) {
    case 0:
      return {s, c};
    case 1:
      return {c, -s};
    case 2:
      return {-s, -c};
    default:
      return {-c, s};
  }
}

// x = k π/2 + r. False when x is not reduced: |x| ≥ 1e5 or non-finite (the C library's values)
// and ±0 (sin keeps the sign of −0); *early then holds the pair.
inline bool Reduce(double x, double* k, double* r, SinCosPair* early) {
  if (!(std::abs(x) < 1e5)) {
    *early = {std::sin(x), std::cos(x)};
    return false;
  }
  if (x == 0.0) {
    *early = {x, 1.0};
    return false;
  }
  *k = (x * kTwoOverPi + kRound) - kRound;
  *r = (x - *k * kP1) - *k * kP1t;
  return true;
}

}  // namespace sincos_detail

// The reference form, one scalar operation at a time.
inline SinCosPair SinCosScalar(double x) {
  using namespace sincos_detail;
  double k = 0.0, r = 0.0;
  SinCosPair early{};
  if (!Reduce(x, &k, &r, &early)) return early;
  const double r2 = r * r;
  double sp = kS[6], cp = kC[6];
  for (int i = 5; i >= 0; --i) {
    sp = kS[i] + r2 * sp;
    cp = kC[i] + r2 * cp;
  }
  const double s = r + r * r2 * sp;
  const double half_r2 = 0.5 * r2;
  const double w = 1.0 - half_r2;
  const double c = w + (((1.0 - w) - half_r2) + r2 * r2 * cp);
  return Quadrant(k, s, c);
}

inline SinCosPair SinCos(double x) {
#if defined(__SSE2__)
  using namespace sincos_detail;
  double k = 0.0, r = 0.0;
  SinCosPair early{};
  if (!Reduce(x, &k, &r, &early)) return early;
  const double r2 = r * r;
  // Lanes [low, high] = [sin, cos]; _mm_set_pd takes (high, low).
  const __m128d z = _mm_set1_pd(r2);
  __m128d p = _mm_set_pd(kC[6], kS[6]);
  for (int i = 5; i >= 0; --i) p = _mm_add_pd(_mm_set_pd(kC[i], kS[i]), _mm_mul_pd(z, p));
  const double half_r2 = 0.5 * r2;
  const double w = 1.0 - half_r2;
  // [r + (r·r²)·S, ((1 − w) − r²/2) + (r²·r²)·C]: an addition commutes exactly.
  const __m128d sum =
      _mm_add_pd(_mm_set_pd((1.0 - w) - half_r2, r), _mm_mul_pd(_mm_set_pd(r2 * r2, r * r2), p));
  const double s = _mm_cvtsd_f64(sum);
  const double c = w + _mm_cvtsd_f64(_mm_unpackhi_pd(sum, sum));
  return Quadrant(k, s, c);
#else
  return SinCosScalar(x);
#endif
}

}  // namespace cranebench
