// The revolute joint at point P between bodies i and j: two rows
//   Phi = r_i + A(phi_i) s_i - r_j - A(phi_j) s_j = 0
// (ground: r = 0, A = I). With a = A s and dA/dphi s = perp(a):
//   Phi_q = [I, perp(a_i)] for body i and [-I, -perp(a_j)] for body j,
//   gamma = -(Phi_q v)_q v = w_i^2 a_i - w_j^2 a_j   (no explicit time),
// and the parameters enter through the attachments s(p) only. Its two
// multipliers are the force the joint applies to body j (world axes; the
// opposite acts on body i). Every function visits the non-zeros in one fixed
// order, so the same code fills a dense matrix, a pattern or a product.
#pragma once

#include <algorithm>

#include "mechsynth/multibody/elements/constraint_element.hpp"

namespace mechsynth::multibody {

struct RevoluteConstraint : ConstraintElement {
  static constexpr int kRows = 2;
  int bi = -1, bj = -1;  ///< moving bodies (-1: ground)
  int ai = 0, aj = 0;    ///< attachments of P to body i and body j
  int row = 0;           ///< first of its two rows

  RevoluteConstraint(const Model& m, const RevoluteJoint& j, int /*index*/, int first_row)
      : bi(movingBody(j.i)), bj(movingBody(j.j)), ai(m.attachment(j.i, j.at)), aj(m.attachment(j.j, j.at)),
        row(first_row) {}

  /// Phi -> out[row], out[row + 1].
  template <class S>
  void phi(const GeometryT<S>& g, const S* q, const Frames<S>& f, double /*t*/, S* out) const {
    Vec2<S> d = rotate(f, bi, g.s[static_cast<size_t>(ai)]) - rotate(f, bj, g.s[static_cast<size_t>(aj)]);
    if (bi >= 0) d += Vec2<S>(q[3 * bi], q[3 * bi + 1]);
    if (bj >= 0) d -= Vec2<S>(q[3 * bj], q[3 * bj + 1]);
    out[row] = d.x();
    out[row + 1] = d.y();
  }

  /// f(row, col, value) for each non-zero of Phi_q.
  template <class S, class F>
  void forEachPhiq(const GeometryT<S>& g, const S* /*q*/, const Frames<S>& fr, F&& f) const {
    const int r = row;
    if (bi >= 0) {
      const Vec2<S> a = rotate(fr, bi, g.s[static_cast<size_t>(ai)]);
      f(r, 3 * bi, S(1.0));
      f(r, 3 * bi + 2, S(-a.y()));
      f(r + 1, 3 * bi + 1, S(1.0));
      f(r + 1, 3 * bi + 2, a.x());
    }
    if (bj >= 0) {
      const Vec2<S> a = rotate(fr, bj, g.s[static_cast<size_t>(aj)]);
      f(r, 3 * bj, S(-1.0));
      f(r, 3 * bj + 2, a.y());
      f(r + 1, 3 * bj + 1, S(-1.0));
      f(r + 1, 3 * bj + 2, S(-a.x()));
    }
  }

  /// gamma (the acceleration right-hand side) -> out[row], out[row + 1].
  template <class S>
  void gamma(const GeometryT<S>& g, const S* /*q*/, const Frames<S>& fr, const S* v, double /*t*/, S* out) const {
    Vec2<S> gm(S(0.0), S(0.0));
    if (bi >= 0) gm += v[3 * bi + 2] * v[3 * bi + 2] * rotate(fr, bi, g.s[static_cast<size_t>(ai)]);
    if (bj >= 0) gm -= v[3 * bj + 2] * v[3 * bj + 2] * rotate(fr, bj, g.s[static_cast<size_t>(aj)]);
    out[row] = gm.x();
    out[row + 1] = gm.y();
  }

  /// f(row, col, value) for d(Phi_q v)/dq: d/dphi of w perp(a) is -w a.
  template <class F>
  void forEachPhiqV_q(const GeometryT<double>& g, const double* /*q*/, const Frames<double>& fr, const double* v,
                      F&& f) const {
    if (bi >= 0) {
      const Vec2<double> a = rotate(fr, bi, g.s[static_cast<size_t>(ai)]);
      const double w = v[3 * bi + 2];
      f(row, 3 * bi + 2, -w * a.x());
      f(row + 1, 3 * bi + 2, -w * a.y());
    }
    if (bj >= 0) {
      const Vec2<double> a = rotate(fr, bj, g.s[static_cast<size_t>(aj)]);
      const double w = v[3 * bj + 2];
      f(row, 3 * bj + 2, w * a.x());
      f(row + 1, 3 * bj + 2, w * a.y());
    }
  }

  /// f(row, col, value) for d(Phi_q^T lambda)/dq: the angle row of body i
  /// holds perp(a_i) . l, whose derivative is -a_i . l; body j the opposite.
  template <class F>
  void forEachPhiqTL_q(const GeometryT<double>& g, const double* /*q*/, const Frames<double>& fr, const double* lambda,
                       F&& f) const {
    const Vec2<double> l(lambda[row], lambda[row + 1]);
    if (bi >= 0) f(3 * bi + 2, 3 * bi + 2, -rotate(fr, bi, g.s[static_cast<size_t>(ai)]).dot(l));
    if (bj >= 0) f(3 * bj + 2, 3 * bj + 2, rotate(fr, bj, g.s[static_cast<size_t>(aj)]).dot(l));
  }

  /// dPhi/dp_k through the attachments, added to out[row..].
  void addPhi_p(const Geometry& g, const double* /*q*/, const Frames<double>& fr, int k, double* out) const {
    const Vec2<double> d = rotatedSp(g, fr, bi, ai, k) - rotatedSp(g, fr, bj, aj, k);
    out[row] += d.x();
    out[row + 1] += d.y();
  }

  /// Phi_q dq/dp + Phi_p for all ns parameters: dq row-major (nq x ns),
  /// out row-major (nc x ns), its two rows overwritten.
  void sensitivityResidual(const Geometry& g, const double* /*q*/, const Frames<double>& fr, int ns, const double* dq,
                           double* out) const {
    const auto m = static_cast<size_t>(ns);
    double* ox = out + static_cast<size_t>(row) * m;
    double* oy = ox + m;
    std::fill_n(ox, 2 * m, 0.0);
    addBodyTerm(g, fr, bi, ai, 1.0, m, dq, ox, oy);
    addBodyTerm(g, fr, bj, aj, -1.0, m, dq, ox, oy);
  }

  /// d(Phi_q v)/dp_k, added to out[row..].
  void addPhiqV_p(const Geometry& g, const double* /*q*/, const Frames<double>& fr, const double* v, int k,
                  double* out) const {
    Vec2<double> d(0.0, 0.0);
    if (bi >= 0) d += v[3 * bi + 2] * perp(rotatedSp(g, fr, bi, ai, k));
    if (bj >= 0) d -= v[3 * bj + 2] * perp(rotatedSp(g, fr, bj, aj, k));
    out[row] += d.x();
    out[row + 1] += d.y();
  }

  /// d(Phi_q^T lambda)/dp_k, added to out (nq).
  void addPhiqTL_p(const Geometry& g, const double* /*q*/, const Frames<double>& fr, const double* lambda, int k,
                   double* out) const {
    const Vec2<double> l(lambda[row], lambda[row + 1]);
    if (bi >= 0) out[3 * bi + 2] += perp(rotatedSp(g, fr, bi, ai, k)).dot(l);
    if (bj >= 0) out[3 * bj + 2] -= perp(rotatedSp(g, fr, bj, aj, k)).dot(l);
  }

  /// Why the builder refuses joint j, to follow "revolute 'name'" (empty: it accepts it).
  static std::string fault(const Model& m, const RevoluteJoint& j) {
    if (!j.at.valid() || j.at.u() >= m.points().size()) return ": unknown point";
    for (BodyIndex b : {j.i, j.j}) {
      if (!bodyFault(m, b).empty()) return ": unknown body";
      if (!carries(m, b, j.at))
        return ": body '" + m.bodies()[b.u()].name + "' does not carry point '" + m.points()[j.at.u()].name + "'";
    }
    if (j.i == j.j) return " joins body '" + m.bodies()[j.i.u()].name + "' to itself";
    return "";
  }

  /// The force the joint applies to body j [force unit, world axes].
  Vec2<double> forceOnJ(const double* lambda) const { return {lambda[row], lambda[row + 1]}; }

 private:
  // sign (dr_b + perp(a) dphi_b + A_b ds/dp) of body b (ground: ds/dp) into the two rows
  static void addBodyTerm(const Geometry& g, const Frames<double>& fr, int b, int att, double sign, size_t m,
                          const double* dq, double* ox, double* oy) {
    const Eigen::Index ld = g.s_p.rows();
    const double* sx = g.s_p.data() + 2 * att;  // s_p(2 att, k) = sx[k ld]
    const double* sy = sx + 1;
    if (b < 0) {
      for (size_t k = 0; k < m; ++k)
        ox[k] += sign * sx[static_cast<Eigen::Index>(k) * ld], oy[k] += sign * sy[static_cast<Eigen::Index>(k) * ld];
      return;
    }
    const Vec2<double> a = rotate(fr, b, g.value.s[static_cast<size_t>(att)]);
    const double c = fr[static_cast<size_t>(b)].x() * sign, sn = fr[static_cast<size_t>(b)].y() * sign;
    const double ax = a.x() * sign, ay = a.y() * sign;
    const double* dx = dq + static_cast<size_t>(3 * b) * m;
    const double* dy = dx + m;
    const double* dphi = dy + m;
    for (size_t k = 0; k < m; ++k) {
      const double px = sx[static_cast<Eigen::Index>(k) * ld], py = sy[static_cast<Eigen::Index>(k) * ld];
      ox[k] += sign * dx[k] - ay * dphi[k] + c * px - sn * py;
      oy[k] += sign * dy[k] + ax * dphi[k] + sn * px + c * py;
    }
  }
};

template <>
struct ElementOf<RevoluteJoint> {
  using type = RevoluteConstraint;
};

}  // namespace mechsynth::multibody
