// The gear pair: body b turns `ratio` times as fast as body a, both
// relative to the carrier c (ground, or an arm), one row on the angles
//   Phi = (phi_b - phi_c) - R (phi_a - phi_c) - theta0(p) = 0,
// theta0 = the same combination at t = 0 (from the geometry's q0). It is
// linear with constant coefficients: Phi_q is +1 at phi_b, -R at phi_a and
// R - 1 at phi_c; gamma, Phi_t and every second derivative vanish, and the
// parameters enter through theta0 only. Its multiplier lambda is the torque
// -lambda the pair applies to body b (and R lambda to body a).
#pragma once

#include <array>
#include <cmath>
#include <string>

#include "mechsynth/multibody/elements/constraint_element.hpp"

namespace mechsynth::multibody {

struct GearConstraint : ConstraintElement {
  static constexpr int kRows = 1;
  int row = 0;
  std::array<int, 3> body{};        ///< moving bodies b, a, c (-1: ground)
  std::array<double, 3> coefficient{};  ///< their angles' coefficients in the row

  GearConstraint(const Model&, const GearPair& gear, int /*index*/, int first_row)
      : row(first_row),
        body{movingBody(gear.b), movingBody(gear.a), movingBody(gear.carrier)},
        coefficient{1.0, -gear.ratio, gear.ratio - 1.0} {}

  template <class S>
  void phi(const GeometryT<S>& g, const S* q, const Frames<S>& /*f*/, double /*t*/, S* out) const {
    S v = zeroLike(q[0]);
    for (int k = 0; k < 3; ++k)
      if (body[k] >= 0) v += coefficient[k] * (q[3 * body[k] + 2] - g.q0(3 * body[k] + 2));
    out[row] = v;
  }

  template <class S, class F>
  void forEachPhiq(const GeometryT<S>& /*g*/, const S* /*q*/, const Frames<S>& /*fr*/, F&& f) const {
    for (int k = 0; k < 3; ++k)
      if (body[k] >= 0) f(row, 3 * body[k] + 2, S(coefficient[k]));
  }

  template <class S>
  void gamma(const GeometryT<S>& /*g*/, const S* /*q*/, const Frames<S>& /*fr*/, const S* /*v*/, double /*t*/,
             S* out) const {
    out[row] = S(0.0);
  }

  /// dPhi/dp_k (through theta0), added to out[row].
  void addPhi_p(const Geometry& g, const double* /*q*/, const Frames<double>& /*fr*/, int k, double* out) const {
    for (int b = 0; b < 3; ++b)
      if (body[b] >= 0) out[row] -= coefficient[b] * g.q0_p(3 * body[b] + 2, k);
  }

  /// Phi_q dq/dp + Phi_p for all ns parameters (row-major), its row overwritten.
  void sensitivityResidual(const Geometry& g, const double* /*q*/, const Frames<double>& /*fr*/, int ns,
                           const double* dq, double* out) const {
    const auto m = static_cast<size_t>(ns);
    double* o = out + static_cast<size_t>(row) * m;
    for (size_t k = 0; k < m; ++k) {
      double v = 0.0;
      for (int b = 0; b < 3; ++b)
        if (body[b] >= 0) {
          const int col = 3 * body[b] + 2;
          v += coefficient[b] * (dq[static_cast<size_t>(col) * m + k] - g.q0_p(col, static_cast<Eigen::Index>(k)));
        }
      o[k] = v;
    }
  }

  /// The torque the pair applies to body b [force unit * length unit].
  double torqueOnB(const double* lambda) const { return -lambda[row]; }

  /// Why the builder refuses the pair, to follow "gear 'name'" (empty: it accepts it).
  static std::string fault(const Model& m, const GearPair& g) {
    for (BodyIndex b : {g.a, g.b, g.carrier})
      if (!bodyFault(m, b).empty()) return ": unknown body";
    if (g.a == g.b) return " turns body '" + m.bodies()[g.a.u()].name + "' against itself";
    if (g.carrier == g.a || g.carrier == g.b) return ": the carrier must be neither of the two gears";
    if (!(std::isfinite(g.ratio) && g.ratio != 0.0)) return ": the ratio must be a finite number other than 0";
    return "";
  }
};

template <>
struct ElementOf<GearPair> {
  using type = GearConstraint;
};

}  // namespace mechsynth::multibody
