// What every element evaluates through: the rotation of each moving body and
// an attachment's world offset. Bodies are numbered among the moving ones
// (q offset 3 b); -1 is ground, whose frame is the world frame.
#pragma once

#include <type_traits>
#include <vector>

#include "mechsynth/multibody/model/geometry.hpp"

namespace mechsynth::multibody {

/// (cos phi, sin phi) of each moving body: computed once per evaluation.
template <class S>
using Frames = std::vector<Vec2<S>>;

/// A(phi_b) s: the vector s of body b's frame in world axes (ground: s).
template <class S>
Vec2<S> rotate(const Frames<S>& f, int b, const Vec2<S>& s) {
  if (b < 0) return s;
  const S& c = f[static_cast<size_t>(b)].x();
  const S& sn = f[static_cast<size_t>(b)].y();
  return Vec2<S>(c * s.x() - sn * s.y(), sn * s.x() + c * s.y());
}

/// A(phi_b) times column k of attachment att's derivative ds/dp.
inline Vec2<double> rotatedSp(const Geometry& g, const Frames<double>& fr, int b, int att, int k) {
  const Vec2<double> ds(g.s_p(2 * att, k), g.s_p(2 * att + 1, k));
  if (b < 0) return ds;
  const double c = fr[static_cast<size_t>(b)].x(), s = fr[static_cast<size_t>(b)].y();
  return {c * ds.x() - s * ds.y(), s * ds.x() + c * ds.y()};
}

/// The vector turned by +90 degrees: dA/dphi s = perp(A s).
inline Vec2<double> perp(const Vec2<double>& a) { return {-a.y(), a.x()}; }

/// Zero with x's gradient size: a dual's zero among sized ones must not be
/// empty (Eigen's AutoDiff adds gradients of different sizes unchecked inside
/// expressions). Plain 0 for double.
template <class S>
S zeroLike(const S& x) {
  if constexpr (std::is_same_v<S, double>) return 0.0;
  else return S(0.0, S::DerType::Zero(x.derivatives().size()));
}

/// The moving-body number of a model body (ground: -1).
inline int movingBody(BodyIndex b) { return b.value - 1; }

}  // namespace mechsynth::multibody
