// The prismatic joint at point P between bodies i and j: body j slides on
// body i along an axis u fixed in body i (ground: in the world), without
// turning relative to it. Two rows:
//   lock:   phi_j - phi_i - theta0(p) = 0   (theta0: the relative angle at t = 0)
//   across: (A_i perp(u)) . d = 0           (axis_row.hpp with e = perp(u))
// u(p), theta0(p) and the attachments come from the geometry. The lock row
// is linear (constant Phi_q, no gamma). Its multipliers: lambda_1 A_i perp(u)
// is the force across the axis on body j (the opposite on body i), and
// -lambda_0 the torque on body j that keeps it from turning relative to i.
#pragma once

#include <algorithm>

#include "mechsynth/multibody/elements/axis_row.hpp"

namespace mechsynth::multibody {

struct PrismaticConstraint {
  static constexpr int kRows = 2;
  AxisRow across;  ///< bodies and attachments
  int index = 0;   ///< its number among the prismatic joints (the geometry's axis, slide_angle)
  int row = 0;     ///< the lock row; the across row follows

  PrismaticConstraint(const Model& m, const PrismaticJoint& j, int joint_index, int first_row)
      : across(AxisRow::of(m, j)),
        index(joint_index),
        row(first_row) {}

  int bi() const { return across.bi; }
  int bj() const { return across.bj; }

  template <class S>
  Vec2<S> normal(const GeometryT<S>& g) const { return AxisRow::perpOf(g.axis[static_cast<size_t>(index)]); }

  template <class S>
  void phi(const GeometryT<S>& g, const S* q, const Frames<S>& f, S* out) const {
    S lock = S(-g.slide_angle[static_cast<size_t>(index)]);
    if (bj() >= 0) lock += q[3 * bj() + 2];
    if (bi() >= 0) lock -= q[3 * bi() + 2];
    out[row] = lock;
    out[row + 1] = across.value(across.parts(g, normal(g), q, f));
  }

  template <class S, class F>
  void forEachPhiq(const GeometryT<S>& g, const S* q, const Frames<S>& fr, F&& f) const {
    if (bj() >= 0) f(row, 3 * bj() + 2, S(1.0));
    if (bi() >= 0) f(row, 3 * bi() + 2, S(-1.0));
    across.forEachGradient(across.parts(g, normal(g), q, fr), row + 1, f);
  }

  template <class S>
  void gamma(const GeometryT<S>& g, const S* q, const Frames<S>& fr, const S* v, S* out) const {
    out[row] = S(0.0);
    out[row + 1] = across.gamma(across.parts(g, normal(g), q, fr), v);
  }

  template <class F>
  void forEachPhiqV_q(const GeometryT<double>& g, const double* q, const Frames<double>& fr, const double* v,
                      F&& f) const {
    across.forEachGradientV_q(across.parts(g, normal(g), q, fr), v, row + 1, f);
  }

  template <class F>
  void forEachPhiqTL_q(const GeometryT<double>& g, const double* q, const Frames<double>& fr, const double* lambda,
                       F&& f) const {
    across.forEachHessian(across.parts(g, normal(g), q, fr), lambda[row + 1], f);
  }

  AxisRow::PartsP partsP(const Geometry& g, const Frames<double>& fr, int k) const {
    return across.partsP(g, fr, perp(Vec2<double>(g.axis_p(2 * index, k), g.axis_p(2 * index + 1, k))), k);
  }

  void addPhi_p(const Geometry& g, const double* q, const Frames<double>& fr, int k, double* out) const {
    out[row] -= g.slide_angle_p(index, k);
    out[row + 1] += across.value_p(across.parts(g.value, normal(g.value), q, fr), partsP(g, fr, k));
  }

  /// Phi_q dq/dp + Phi_p for all ns parameters (row-major), its two rows overwritten.
  void sensitivityResidual(const Geometry& g, const double* q, const Frames<double>& fr, int ns, const double* dq,
                           double* out) const {
    const auto m = static_cast<size_t>(ns);
    double* o0 = out + static_cast<size_t>(row) * m;
    double* o1 = o0 + m;
    const auto p = across.parts(g.value, normal(g.value), q, fr);
    for (size_t k = 0; k < m; ++k) {
      const auto kk = static_cast<int>(k);
      double lock = -g.slide_angle_p(index, kk);
      if (bj() >= 0) lock += dq[static_cast<size_t>(3 * bj() + 2) * m + k];
      if (bi() >= 0) lock -= dq[static_cast<size_t>(3 * bi() + 2) * m + k];
      o0[k] = lock;
      o1[k] = across.gradientTimes(p, dq + k, m) + across.value_p(p, partsP(g, fr, kk));
    }
  }

  void addPhiqV_p(const Geometry& g, const double* q, const Frames<double>& fr, const double* v, int k,
                  double* out) const {
    out[row + 1] += across.gradientV_p(across.parts(g.value, normal(g.value), q, fr), partsP(g, fr, k), v);
  }

  void addPhiqTL_p(const Geometry& g, const double* q, const Frames<double>& fr, const double* lambda, int k,
                   double* out) const {
    across.addGradient_p(across.parts(g.value, normal(g.value), q, fr), partsP(g, fr, k), lambda[row + 1], out);
  }

  /// The force across the axis on body j [force unit, world axes], and the torque that locks the rotation.
  Vec2<double> forceOnJ(const Geometry& g, const Frames<double>& fr, const double* lambda) const {
    return lambda[row + 1] * rotate(fr, bi(), normal(g.value));
  }
  double torqueOnJ(const double* lambda) const { return -lambda[row]; }
};

}  // namespace mechsynth::multibody
