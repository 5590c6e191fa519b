// Arithmetic that holds for every scalar the geometry is evaluated in
// (double, Jet2 and Eigen's AutoDiff duals).
//
// Eigen's AutoDiffScalar gives a constant an empty gradient and makes two
// operands' gradients the same size only where both are stored vectors. A
// sum of two products (a lazy expression each) or its atan2 combines the
// gradients unchecked, and an empty one then silently drops the other's
// derivative: a four-bar whose crank depends on no parameter got wrong
// sensitivities for its ground pivot. So every constant of a dual
// evaluation carries a zero gradient of the parameters' size (constantLike),
// and atan2 and hypot, the two binary functions, are written here.
#pragma once

#include <cmath>
#include <span>
#include <type_traits>

#include "mechsynth/multibody/model/expression.hpp"
#include "mechsynth/multibody/model/jet.hpp"

namespace mechsynth::multibody {

template <class S>
inline constexpr bool kIsDual = !std::is_floating_point_v<S> && !std::is_same_v<S, Jet2>;

/// The number v as an S whose gradient (if any) is zero and as long as the
/// parameters' in p.
template <class S>
S constantLike(double v, std::span<const S> p) {
  if constexpr (kIsDual<S>) {
    const auto n = p.empty() ? 0 : p.front().derivatives().size();
    return S(v, S::DerType::Zero(n));
  } else {
    return S(v);
  }
}

/// x's gradient, or zeros of size n where x's is empty (a constant's).
template <class S>
typename S::DerType gradientOf(const S& x, Eigen::Index n) {
  if (x.derivatives().size() == n) return x.derivatives();
  return S::DerType::Zero(n);
}

template <class S>
S atan2Of(const S& y, const S& x) {
  if constexpr (!kIsDual<S>) {
    using std::atan2;
    return atan2(y, x);
  } else {
    const double yv = y.value(), xv = x.value(), r2 = yv * yv + xv * xv;
    const auto n = std::max(y.derivatives().size(), x.derivatives().size());
    return S(std::atan2(yv, xv), (xv / r2) * gradientOf(y, n) - (yv / r2) * gradientOf(x, n));
  }
}

template <class S>
S hypotOf(const S& a, const S& b) {
  if constexpr (!kIsDual<S>) {
    using std::sqrt;
    return sqrt(a * a + b * b);
  } else {
    const double av = a.value(), bv = b.value(), r = std::hypot(av, bv);
    const auto n = std::max(a.derivatives().size(), b.derivatives().size());
    return S(r, (av / r) * gradientOf(a, n) + (bv / r) * gradientOf(b, n));
  }
}

}  // namespace mechsynth::multibody
