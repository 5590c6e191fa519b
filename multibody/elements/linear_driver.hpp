// The linear driver of a prismatic joint: the slide of body j along the
// joint's axis, (A_i u) . d (axis_row.hpp with e = u; zero at t = 0, where
// P's two copies coincide), follows a law f(t) [length]:
//   Phi = (A_i u) . d - (f(t) - f(0)) = 0,
// Phi_t = -f'(t) and gamma = f''(t) plus the row's velocity terms. Its
// multiplier lambda makes -lambda A_i u the driving force on body j along
// the axis (the opposite on body i).
#pragma once

#include "mechsynth/multibody/elements/axis_row.hpp"

namespace mechsynth::multibody {

struct LinearDriverConstraint : ConstraintElement {
  static constexpr int kRows = 1;
  AxisRow along;     ///< the driven joint's bodies and attachments
  int prismatic = 0;  ///< the driven joint's number (the geometry's axis)
  MotionLaw law;
  double f0 = 0.0;    ///< law(0)
  int row = 0;

  LinearDriverConstraint(const Model& m, const Driver& d, int /*index*/, int first_row)
      : along(AxisRow::of(m, m.prismatics()[d.prismatic.u()])),
        prismatic(d.prismatic.value),
        law(d.law),
        f0(d.law.derivative(0, 0.0)),
        row(first_row) {}

  template <class S>
  const Vec2<S>& axis(const GeometryT<S>& g) const { return g.axis[static_cast<size_t>(prismatic)]; }

  template <class S>
  void phi(const GeometryT<S>& g, const S* q, const Frames<S>& f, double t, S* out) const {
    out[row] = along.value(along.parts(g, axis(g), q, f)) - S(law.derivative(0, t) - f0);
  }

  template <class S, class F>
  void forEachPhiq(const GeometryT<S>& g, const S* q, const Frames<S>& fr, F&& f) const {
    along.forEachGradient(along.parts(g, axis(g), q, fr), row, f);
  }

  void phiT(double t, double* out) const { out[row] = -law.derivative(1, t); }

  template <class S>
  void gamma(const GeometryT<S>& g, const S* q, const Frames<S>& fr, const S* v, double t, S* out) const {
    out[row] = along.gamma(along.parts(g, axis(g), q, fr), v) + S(law.derivative(2, t));
  }

  template <class F>
  void forEachPhiqV_q(const GeometryT<double>& g, const double* q, const Frames<double>& fr, const double* v,
                      F&& f) const {
    along.forEachGradientV_q(along.parts(g, axis(g), q, fr), v, row, f);
  }

  template <class F>
  void forEachPhiqTL_q(const GeometryT<double>& g, const double* q, const Frames<double>& fr, const double* lambda,
                       F&& f) const {
    along.forEachHessian(along.parts(g, axis(g), q, fr), lambda[row], f);
  }

  AxisRow::PartsP partsP(const Geometry& g, const Frames<double>& fr, int k) const {
    return along.partsP(g, fr, Vec2<double>(g.axis_p(2 * prismatic, k), g.axis_p(2 * prismatic + 1, k)), k);
  }

  void addPhi_p(const Geometry& g, const double* q, const Frames<double>& fr, int k, double* out) const {
    out[row] += along.value_p(along.parts(g.value, axis(g.value), q, fr), partsP(g, fr, k));
  }

  void sensitivityResidual(const Geometry& g, const double* q, const Frames<double>& fr, int ns, const double* dq,
                           double* out) const {
    const auto m = static_cast<size_t>(ns);
    double* o = out + static_cast<size_t>(row) * m;
    const auto p = along.parts(g.value, axis(g.value), q, fr);
    for (size_t k = 0; k < m; ++k)
      o[k] = along.gradientTimes(p, dq + k, m) + along.value_p(p, partsP(g, fr, static_cast<int>(k)));
  }

  void addPhiqV_p(const Geometry& g, const double* q, const Frames<double>& fr, const double* v, int k,
                  double* out) const {
    out[row] += along.gradientV_p(along.parts(g.value, axis(g.value), q, fr), partsP(g, fr, k), v);
  }

  void addPhiqTL_p(const Geometry& g, const double* q, const Frames<double>& fr, const double* lambda, int k,
                   double* out) const {
    along.addGradient_p(along.parts(g.value, axis(g.value), q, fr), partsP(g, fr, k), lambda[row], out);
  }

  /// The slide at time t [length].
  double slide(double t) const { return law.derivative(0, t) - f0; }
  /// The driving force on body j along the axis [force unit, world axes].
  Vec2<double> forceOnJ(const Geometry& g, const Frames<double>& fr, const double* lambda) const {
    return -lambda[row] * rotate(fr, along.bi, axis(g.value));
  }
};

}  // namespace mechsynth::multibody
