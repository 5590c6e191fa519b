// Second-order forward-mode number: a value with its first and second
// derivatives along one variable. Evaluates a driver law f(t) given as an
// expression together with f'(t) and f''(t), exactly.
#pragma once

#include <cmath>

namespace mechsynth::multibody {

struct Jet2 {
  double v = 0.0, d = 0.0, dd = 0.0;
  Jet2() = default;
  Jet2(double value) : v(value) {}  // NOLINT: constants mix with jets
  Jet2(double value, double d1, double d2) : v(value), d(d1), dd(d2) {}
};

inline Jet2 operator-(const Jet2& a) { return {-a.v, -a.d, -a.dd}; }
inline Jet2 operator+(const Jet2& a, const Jet2& b) { return {a.v + b.v, a.d + b.d, a.dd + b.dd}; }
inline Jet2 operator-(const Jet2& a, const Jet2& b) { return {a.v - b.v, a.d - b.d, a.dd - b.dd}; }
inline Jet2 operator*(const Jet2& a, const Jet2& b) {
  return {a.v * b.v, a.d * b.v + a.v * b.d, a.dd * b.v + 2 * a.d * b.d + a.v * b.dd};
}
inline Jet2 operator/(const Jet2& a, const Jet2& b) {
  const double q = a.v / b.v;
  const double qd = (a.d - q * b.d) / b.v;
  const double qdd = (a.dd - 2 * qd * b.d - q * b.dd) / b.v;
  return {q, qd, qdd};
}
// g(a) with g', g'' at a.v: (g(a))'' = g'' a'^2 + g' a''
inline Jet2 chain(const Jet2& a, double g, double g1, double g2) { return {g, g1 * a.d, g2 * a.d * a.d + g1 * a.dd}; }
inline Jet2 sin(const Jet2& a) { return chain(a, std::sin(a.v), std::cos(a.v), -std::sin(a.v)); }
inline Jet2 cos(const Jet2& a) { return chain(a, std::cos(a.v), -std::sin(a.v), -std::cos(a.v)); }
inline Jet2 tan(const Jet2& a) {
  const double t = std::tan(a.v), s2 = 1 + t * t;
  return chain(a, t, s2, 2 * t * s2);
}
inline Jet2 sqrt(const Jet2& a) {
  const double r = std::sqrt(a.v);
  return chain(a, r, 0.5 / r, -0.25 / (r * a.v));
}
inline Jet2 atan(const Jet2& a) {
  const double s = 1 + a.v * a.v;
  return chain(a, std::atan(a.v), 1 / s, -2 * a.v / (s * s));
}
inline Jet2 atan2(const Jet2& y, const Jet2& x) {
  // atan2 = atan(y / x) up to a constant; derivatives from y/x are exact where x != 0,
  // and from -x/y (atan2 = pi/2 - atan(x/y)) elsewhere.
  const double value = std::atan2(y.v, x.v);
  const Jet2 r = std::abs(x.v) >= std::abs(y.v) ? atan(y / x) : -atan(x / y);
  return {value, r.d, r.dd};
}

}  // namespace mechsynth::multibody
