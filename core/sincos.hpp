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
#pragma once

#include <cmath>

namespace cranebench {

struct SinCosPair {
  double sin, cos;
};

inline SinCosPair SinCos(double x) {
  if (!(std::abs(x) < 1e5)) return {std::sin(x), std::cos(x)};
  if (x == 0.0) return {x, 1.0};  // keeps the sign of −0
  constexpr double kTwoOverPi = 6.36619772367581382433e-01;
  constexpr double kP1 = 1.57079632673412561417e+00;   // π/2, first 33 bits
  constexpr double kP1t = 6.07710050650619224932e-11;  // π/2 − kP1
  constexpr double kRound = 6755399441055744.0;        // 1.5 · 2^52: adding it rounds to integer
  const double k = (x * kTwoOverPi + kRound) - kRound;
  const double r = (x - k * kP1) - k * kP1t;
  const double r2 = r * r;
  const double s =
      r + r * r2 *
              (-1.0 / 6 +
               r2 * (1.0 / 120 +
                     r2 * (-1.0 / 5040 +
                           r2 * (1.0 / 362880 +
                                 r2 * (-1.0 / 39916800 +
                                       r2 * (1.0 / 6227020800 + r2 * (-1.0 / 1307674368000)))))));
  // 1 − r²/2 loses the low bits of r²/2; they are added back (w + ((1 − w) − r²/2)).
  const double half_r2 = 0.5 * r2;
  const double w = 1.0 - half_r2;
  const double c =
      w + (((1.0 - w) - half_r2) +
           r2 * r2 *
               (1.0 / 24 +
                r2 * (-1.0 / 720 +
                      r2 * (1.0 / 40320 +
                            r2 * (-1.0 / 3628800 +
                                  r2 * (1.0 / 479001600 + r2 * (-1.0 / 87178291200 +
                                                                r2 * (1.0 / 20922789888000))))))));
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

}  // namespace cranebench
