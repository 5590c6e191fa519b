// One row shared by the prismatic joint and the linear driver: the
// component along a direction e fixed in body i (ground: in the world) of
// the separation of the two bodies' copies of point P,
//   g = E . d,   E = A_i e,   d = r_j + A_j s_j - r_i - A_i s_i.
// The prismatic joint's across row has e = perp(u) (g = 0: no motion across
// the axis u); the linear driver's has e = u (g = the slide). With a = A s,
// dA/dphi x = perp(A x) and c = r_j + a_j - r_i (so that d = c - a_i):
//   dg/dr_i = -E, dg/dr_j = E, dg/dphi_j = E . perp(a_j), dg/dphi_i = perp(E) . c;
// the Hessian's non-zeros (r_i, phi_i) = -perp(E), (r_j, phi_i) = perp(E),
// (phi_j, phi_j) = -E . a_j, (phi_i, phi_j) = E . a_j, (phi_i, phi_i) = -E . c;
// and -(g_q v)_q v = -[2 w_i perp(E) . (v_j + w_j perp(a_j) - v_i) - w_j^2 E . a_j - w_i^2 E . c].
// The parameters enter through e(p) and the attachments s(p).
#pragma once

#include "mechsynth/multibody/elements/constraint_element.hpp"

namespace mechsynth::multibody {

struct AxisRow {
  int bi = -1, bj = -1;  ///< moving bodies (-1: ground)
  int ai = 0, aj = 0;    ///< attachments of P to body i and body j

  /// The row of prismatic joint j: its guide, its slider and their copies of its point.
  static AxisRow of(const Model& m, const PrismaticJoint& j) {
    return {movingBody(j.i), movingBody(j.j), m.attachment(j.i, j.at), m.attachment(j.j, j.at)};
  }

  template <class S>
  static Vec2<S> perpOf(const Vec2<S>& x) { return Vec2<S>(-x.y(), x.x()); }

  /// E, a_i, a_j and c at a configuration.
  template <class S>
  struct Parts {
    Vec2<S> E, ai, aj, c;
  };
  template <class S>
  Parts<S> parts(const GeometryT<S>& g, const Vec2<S>& e, const S* q, const Frames<S>& f) const {
    Parts<S> p;
    p.E = rotate(f, bi, e);
    p.ai = rotate(f, bi, g.s[static_cast<size_t>(ai)]);
    p.aj = rotate(f, bj, g.s[static_cast<size_t>(aj)]);
    p.c = p.aj;
    if (bj >= 0) p.c += Vec2<S>(q[3 * bj], q[3 * bj + 1]);
    if (bi >= 0) p.c -= Vec2<S>(q[3 * bi], q[3 * bi + 1]);
    return p;
  }

  template <class S>
  S value(const Parts<S>& p) const { return p.E.dot(p.c - p.ai); }

  /// f(row, col, value) for the row's gradient in q.
  template <class S, class F>
  void forEachGradient(const Parts<S>& p, int row, F&& f) const {
    if (bi >= 0) {
      f(row, 3 * bi, S(-p.E.x()));
      f(row, 3 * bi + 1, S(-p.E.y()));
      f(row, 3 * bi + 2, perpOf(p.E).dot(p.c));
    }
    if (bj >= 0) {
      f(row, 3 * bj, p.E.x());
      f(row, 3 * bj + 1, p.E.y());
      f(row, 3 * bj + 2, p.E.dot(perpOf(p.aj)));
    }
  }

  /// v_j + w_j perp(a_j) - v_i.
  template <class S>
  Vec2<S> relativeVelocity(const Parts<S>& p, const S* v) const {
    const S wj = bj >= 0 ? v[3 * bj + 2] : zeroLike(v[0]);
    Vec2<S> rel = wj * perpOf(p.aj);
    if (bj >= 0) rel += Vec2<S>(v[3 * bj], v[3 * bj + 1]);
    if (bi >= 0) rel -= Vec2<S>(v[3 * bi], v[3 * bi + 1]);
    return rel;
  }

  /// -(g_q v)_q v: the row's part of gamma without its explicit time terms.
  template <class S>
  S gamma(const Parts<S>& p, const S* v) const {
    const S wi = bi >= 0 ? v[3 * bi + 2] : zeroLike(v[0]), wj = bj >= 0 ? v[3 * bj + 2] : zeroLike(v[0]);
    return -(S(2.0) * wi * perpOf(p.E).dot(relativeVelocity(p, v)) - wj * wj * p.E.dot(p.aj) - wi * wi * p.E.dot(p.c));
  }

  /// f(row, col, value) for d(g_q v)/dq.
  template <class F>
  void forEachGradientV_q(const Parts<double>& p, const double* v, int row, F&& f) const {
    const double wi = bi >= 0 ? v[3 * bi + 2] : 0.0, wj = bj >= 0 ? v[3 * bj + 2] : 0.0;
    const Vec2<double> pE = perpOf(p.E);
    if (bi >= 0) {
      f(row, 3 * bi, -wi * pE.x());
      f(row, 3 * bi + 1, -wi * pE.y());
      f(row, 3 * bi + 2, pE.dot(relativeVelocity(p, v)) - wi * p.E.dot(p.c));
    }
    if (bj >= 0) {
      f(row, 3 * bj, wi * pE.x());
      f(row, 3 * bj + 1, wi * pE.y());
      f(row, 3 * bj + 2, (wi - wj) * p.E.dot(p.aj));
    }
  }

  /// f(row, col, value) for l times the row's Hessian in q.
  template <class F>
  void forEachHessian(const Parts<double>& p, double l, F&& f) const {
    const Vec2<double> pE = perpOf(p.E);
    if (bi >= 0) {
      const int a = 3 * bi + 2;
      f(3 * bi, a, -l * pE.x());
      f(3 * bi + 1, a, -l * pE.y());
      f(a, 3 * bi, -l * pE.x());
      f(a, 3 * bi + 1, -l * pE.y());
      f(a, a, -l * p.E.dot(p.c));
      if (bj >= 0) {
        f(3 * bj, a, l * pE.x());
        f(3 * bj + 1, a, l * pE.y());
        f(a, 3 * bj, l * pE.x());
        f(a, 3 * bj + 1, l * pE.y());
        f(a, 3 * bj + 2, l * p.E.dot(p.aj));
        f(3 * bj + 2, a, l * p.E.dot(p.aj));
      }
    }
    if (bj >= 0) f(3 * bj + 2, 3 * bj + 2, -l * p.E.dot(p.aj));
  }

  /// The derivatives of E, a_i and a_j with respect to parameter k, given de/dp_k.
  struct PartsP {
    Vec2<double> E, ai, aj;
  };
  PartsP partsP(const Geometry& g, const Frames<double>& fr, const Vec2<double>& de, int k) const {
    return {rotate(fr, bi, de), rotatedSp(g, fr, bi, ai, k), rotatedSp(g, fr, bj, aj, k)};
  }
  /// dg/dp_k.
  double value_p(const Parts<double>& p, const PartsP& dp) const {
    return dp.E.dot(p.c - p.ai) + p.E.dot(dp.aj - dp.ai);
  }
  /// g_q dq for one parameter: dq points at its column, stride m between coordinates.
  double gradientTimes(const Parts<double>& p, const double* dq, size_t m) const {
    double s = 0.0;
    if (bj >= 0) {
      const double* d = dq + static_cast<size_t>(3 * bj) * m;
      s += p.E.x() * d[0] + p.E.y() * d[m] + p.E.dot(perpOf(p.aj)) * d[2 * m];
    }
    if (bi >= 0) {
      const double* d = dq + static_cast<size_t>(3 * bi) * m;
      s += -p.E.x() * d[0] - p.E.y() * d[m] + perpOf(p.E).dot(p.c) * d[2 * m];
    }
    return s;
  }
  /// d(g_q v)/dp_k.
  double gradientV_p(const Parts<double>& p, const PartsP& dp, const double* v) const {
    const double wi = bi >= 0 ? v[3 * bi + 2] : 0.0, wj = bj >= 0 ? v[3 * bj + 2] : 0.0;
    return dp.E.dot(relativeVelocity(p, v)) + wj * p.E.dot(perp(dp.aj)) + wi * perp(dp.E).dot(p.c) +
           wi * perp(p.E).dot(dp.aj);
  }
  /// l d(g_q)/dp_k, added to out (nq).
  void addGradient_p(const Parts<double>& p, const PartsP& dp, double l, double* out) const {
    if (bi >= 0) {
      out[3 * bi] -= l * dp.E.x();
      out[3 * bi + 1] -= l * dp.E.y();
      out[3 * bi + 2] += l * (perp(dp.E).dot(p.c) + perp(p.E).dot(dp.aj));
    }
    if (bj >= 0) {
      out[3 * bj] += l * dp.E.x();
      out[3 * bj + 1] += l * dp.E.y();
      out[3 * bj + 2] += l * (dp.E.dot(perp(p.aj)) + p.E.dot(perp(dp.aj)));
    }
  }
};

}  // namespace mechsynth::multibody
