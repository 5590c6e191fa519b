// The slide joints at point P between bodies i and j: body j slides on body
// i along an axis u fixed in body i (ground: in the world). A prismatic joint
// keeps j from turning relative to i; a pin in a slot lets it turn about P.
// Their rows:
//   lock:   phi_j - phi_i - theta0(p) = 0   (theta0: the relative angle at t = 0; prismatic only)
//   across: (A_i perp(u)) . d = 0           (axis_row.hpp with e = perp(u))
// u(p), theta0(p) and the attachments come from the geometry. The lock row
// is linear (constant Phi_q, no gamma). The multipliers: lambda_across
// A_i perp(u) is the force across the axis on body j (the opposite on body
// i), and -lambda_lock the torque on body j that keeps it from turning.
#pragma once

#include <algorithm>

#include "mechsynth/multibody/elements/axis_row.hpp"

namespace mechsynth::multibody {

struct PrismaticConstraint : ConstraintElement {
  AxisRow across;  ///< bodies and attachments
  int index = 0;   ///< its number among the slide joints (the geometry's axis, slide_angle)
  int row = 0;     ///< its first row: the lock row if it locks, else the across row
  bool lock = true;

  PrismaticConstraint(const Model& m, const PrismaticJoint& j, int joint_index, int first_row)
      : across(AxisRow::of(m, j)),
        index(joint_index),
        row(first_row),
        lock(!j.turns) {}

  int acrossRow() const { return lock ? row + 1 : row; }
  int rows() const { return lock ? 2 : 1; }

  int bi() const { return across.bi; }
  int bj() const { return across.bj; }

  template <class S>
  Vec2<S> normal(const GeometryT<S>& g) const { return AxisRow::perpOf(g.axis[static_cast<size_t>(index)]); }

  template <class S>
  void phi(const GeometryT<S>& g, const S* q, const Frames<S>& f, double /*t*/, S* out) const {
    if (lock) {
      S turn = S(-g.slide_angle[static_cast<size_t>(index)]);
      if (bj() >= 0) turn += q[3 * bj() + 2];
      if (bi() >= 0) turn -= q[3 * bi() + 2];
      out[row] = turn;
    }
    out[acrossRow()] = across.value(across.parts(g, normal(g), q, f));
  }

  template <class S, class F>
  void forEachPhiq(const GeometryT<S>& g, const S* q, const Frames<S>& fr, F&& f) const {
    if (lock && bj() >= 0) f(row, 3 * bj() + 2, S(1.0));
    if (lock && bi() >= 0) f(row, 3 * bi() + 2, S(-1.0));
    across.forEachGradient(across.parts(g, normal(g), q, fr), acrossRow(), f);
  }

  template <class S>
  void gamma(const GeometryT<S>& g, const S* q, const Frames<S>& fr, const S* v, double /*t*/, S* out) const {
    if (lock) out[row] = S(0.0);
    out[acrossRow()] = across.gamma(across.parts(g, normal(g), q, fr), v);
  }

  template <class F>
  void forEachPhiqV_q(const GeometryT<double>& g, const double* q, const Frames<double>& fr, const double* v,
                      F&& f) const {
    across.forEachGradientV_q(across.parts(g, normal(g), q, fr), v, acrossRow(), f);
  }

  template <class F>
  void forEachPhiqTL_q(const GeometryT<double>& g, const double* q, const Frames<double>& fr, const double* lambda,
                       F&& f) const {
    across.forEachHessian(across.parts(g, normal(g), q, fr), lambda[acrossRow()], f);
  }

  AxisRow::PartsP partsP(const Geometry& g, const Frames<double>& fr, int k) const {
    return across.partsP(g, fr, perp(Vec2<double>(g.axis_p(2 * index, k), g.axis_p(2 * index + 1, k))), k);
  }

  void addPhi_p(const Geometry& g, const double* q, const Frames<double>& fr, int k, double* out) const {
    if (lock) out[row] -= g.slide_angle_p(index, k);
    out[acrossRow()] += across.value_p(across.parts(g.value, normal(g.value), q, fr), partsP(g, fr, k));
  }

  /// Phi_q dq/dp + Phi_p for all ns parameters (row-major), its rows overwritten.
  void sensitivityResidual(const Geometry& g, const double* q, const Frames<double>& fr, int ns, const double* dq,
                           double* out) const {
    const auto m = static_cast<size_t>(ns);
    double* o0 = out + static_cast<size_t>(row) * m;
    double* o1 = out + static_cast<size_t>(acrossRow()) * m;
    const auto p = across.parts(g.value, normal(g.value), q, fr);
    for (size_t k = 0; k < m; ++k) {
      const auto kk = static_cast<int>(k);
      if (lock) {
        double turn = -g.slide_angle_p(index, kk);
        if (bj() >= 0) turn += dq[static_cast<size_t>(3 * bj() + 2) * m + k];
        if (bi() >= 0) turn -= dq[static_cast<size_t>(3 * bi() + 2) * m + k];
        o0[k] = turn;
      }
      o1[k] = across.gradientTimes(p, dq + k, m) + across.value_p(p, partsP(g, fr, kk));
    }
  }

  void addPhiqV_p(const Geometry& g, const double* q, const Frames<double>& fr, const double* v, int k,
                  double* out) const {
    out[acrossRow()] += across.gradientV_p(across.parts(g.value, normal(g.value), q, fr), partsP(g, fr, k), v);
  }

  void addPhiqTL_p(const Geometry& g, const double* q, const Frames<double>& fr, const double* lambda, int k,
                   double* out) const {
    across.addGradient_p(across.parts(g.value, normal(g.value), q, fr), partsP(g, fr, k), lambda[acrossRow()], out);
  }

  /// Why the builder refuses joint s, to follow "prismatic 'name'" (empty: it accepts it).
  static std::string fault(const Model& m, const PrismaticJoint& s) {
    const auto& points = m.points();
    if (!s.at.valid() || s.at.u() >= points.size()) return ": unknown point";
    if (!bodyFault(m, s.i).empty() || !bodyFault(m, s.j).empty()) return ": unknown body";
    if (s.i == s.j) return " joins body '" + m.bodies()[s.i.u()].name + "' to itself";
    if (!carries(m, s.j, s.at))
      return std::string(": the ") + (s.turns ? "pin's body '" : "slider '") + m.bodies()[s.j.u()].name +
             "' does not carry point '" + points[s.at.u()].name + "'";
    if (!s.angle) {
      if (!s.toward.valid() || s.toward.u() >= points.size()) return ": the axis needs an angle or a second point";
      if (s.toward == s.at) return ": the axis runs from '" + points[s.at.u()].name + "' toward itself";
    }
    return "";
  }

  /// The force across the axis on body j [force unit, world axes], and the torque that locks the rotation.
  Vec2<double> forceOnJ(const Geometry& g, const Frames<double>& fr, const double* lambda) const {
    return lambda[acrossRow()] * rotate(fr, bi(), normal(g.value));
  }
  double torqueOnJ(const double* lambda) const { return lock ? -lambda[row] : 0.0; }
};

template <>
struct ElementOf<PrismaticJoint> {
  using type = PrismaticConstraint;
};

}  // namespace mechsynth::multibody
