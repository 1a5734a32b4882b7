// Second-order Taylor jets: a value with its first and second derivative along one parameter
// (time). Arithmetic follows the product and chain rules exactly, so a formula written once on
// Jets yields ẋ and ẍ with no hand differentiation (used for the crane-frame reference).
#pragma once

#include <cmath>

#include "core/sincos.hpp"

namespace cranebench {

struct Jet {
  double v = 0.0, d = 0.0, dd = 0.0;  // f, f', f''
  constexpr Jet() = default;
  constexpr Jet(double value) : v(value) {}  // NOLINT: constants promote implicitly
  constexpr Jet(double value, double first, double second) : v(value), d(first), dd(second) {}
};

constexpr Jet operator+(Jet a, Jet b) {
  return {a.v + b.v, a.d + b.d, a.dd + b.dd};
}
constexpr Jet operator-(Jet a, Jet b) {
  return {a.v - b.v, a.d - b.d, a.dd - b.dd};
}
constexpr Jet operator-(Jet a) {
  return {-a.v, -a.d, -a.dd};
}
constexpr Jet operator*(Jet a, Jet b) {
  return {a.v * b.v, a.d * b.v + a.v * b.d, a.dd * b.v + 2.0 * a.d * b.d + a.v * b.dd};
}
constexpr Jet operator/(Jet a, Jet b) {
  const double h = a.v / b.v;
  const double hd = (a.d - h * b.d) / b.v;
  return {h, hd, (a.dd - 2.0 * hd * b.d - h * b.dd) / b.v};
}
// sin and cos of a jet from sin and cos of its value (one SinCos serves both).
constexpr Jet Sin(Jet a, SinCosPair sc) {
  return {sc.sin, sc.cos * a.d, sc.cos * a.dd - sc.sin * a.d * a.d};
}
constexpr Jet Cos(Jet a, SinCosPair sc) {
  return {sc.cos, -sc.sin * a.d, -sc.sin * a.dd - sc.cos * a.d * a.d};
}
inline Jet sin(Jet a) {
  return Sin(a, SinCos(a.v));
}
inline Jet cos(Jet a) {
  return Cos(a, SinCos(a.v));
}

}  // namespace cranebench
