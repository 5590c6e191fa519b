// The angle driver: body j turns relative to body i (ground for a body's
// absolute angle) by a prescribed law f(t) [rad], one row
//   Phi = phi_j - phi_i - theta0(p) - (f(t) - f(0)) = 0,
// theta0 the angle at t = 0 from the geometry. Phi_q is +1 at phi_j and -1
// at phi_i, Phi_t = -f'(t), gamma = f''(t); the parameters enter through
// theta0 only. Its multiplier lambda makes the driving torque -lambda on
// body j (the row has +1 at the driven angle).
#pragma once

#include "mechsynth/multibody/elements/constraint_element.hpp"

namespace mechsynth::multibody {

struct AngleDriverConstraint : ConstraintElement {
  static constexpr int kRows = 1;
  int bi = -1, bj = -1;  ///< moving bodies (-1: ground)
  MotionLaw law;
  double f0 = 0.0;  ///< law(0), which every Phi would otherwise evaluate again
  int index = 0;    ///< its number among the drivers (geometry's driver_offset)
  int row = 0;

  AngleDriverConstraint(const Model& m, const Driver& d, int driver_index, int first_row)
      : law(d.law), f0(d.law.derivative(0, 0.0)), index(driver_index), row(first_row) {
    if (d.kind == Driver::Kind::BodyAngle) {
      bj = movingBody(d.body);
    } else {
      const auto& j = m.joints()[d.joint.u()];
      bi = movingBody(j.i), bj = movingBody(j.j);
    }
  }

  template <class S>
  void phi(const GeometryT<S>& g, const S* q, const Frames<S>& /*f*/, double t, S* out) const {
    S v = S(-g.driver_offset[static_cast<size_t>(index)] - (law.derivative(0, t) - f0));
    if (bj >= 0) v += q[3 * bj + 2];
    if (bi >= 0) v -= q[3 * bi + 2];
    out[row] = v;
  }

  template <class S, class F>
  void forEachPhiq(const GeometryT<S>& /*g*/, const S* /*q*/, const Frames<S>& /*fr*/, F&& f) const {
    if (bj >= 0) f(row, 3 * bj + 2, S(1.0));
    if (bi >= 0) f(row, 3 * bi + 2, S(-1.0));
  }

  void phiT(double t, double* out) const { out[row] = -law.derivative(1, t); }

  template <class S>
  void gamma(const GeometryT<S>& /*g*/, const S* /*q*/, const Frames<S>& /*fr*/, const S* /*v*/, double t,
             S* out) const { out[row] = S(law.derivative(2, t)); }

  /// dPhi/dp_k, added to out[row].
  void addPhi_p(const Geometry& g, const double* /*q*/, const Frames<double>& /*fr*/, int k, double* out) const { out[row] -= g.offset_p(index, k); }

  /// Phi_q dq/dp + Phi_p for all ns parameters (row-major), its row overwritten.
  void sensitivityResidual(const Geometry& g, const double* /*q*/, const Frames<double>& /*fr*/, int ns,
                           const double* dq, double* out) const {
    const auto m = static_cast<size_t>(ns);
    double* o = out + static_cast<size_t>(row) * m;
    for (size_t k = 0; k < m; ++k) {
      double v = -g.offset_p(static_cast<Eigen::Index>(index), static_cast<Eigen::Index>(k));
      if (bj >= 0) v += dq[static_cast<size_t>(3 * bj + 2) * m + k];
      if (bi >= 0) v -= dq[static_cast<size_t>(3 * bi + 2) * m + k];
      o[k] = v;
    }
  }

  /// The driven relative angle at time t [rad].
  double angle(const GeometryT<double>& g, double t) const {
    return g.driver_offset[static_cast<size_t>(index)] + law.derivative(0, t) - law.derivative(0, 0.0);
  }

  /// The torque the driver applies to body j [force unit * length unit].
  double torqueOnJ(const double* lambda) const { return -lambda[row]; }
};

}  // namespace mechsynth::multibody
