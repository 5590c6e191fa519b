// The point-to-point spring-damper between P on body a and R on body b, as a
// generalised force in centroidal absolute coordinates: with d = r_R - r_P,
// L = |d|, u = d / L and the tension f = k (L - L0) + c dL/dt,
//   Q_a += (f u, perp(A_a s_P) . f u),   Q_b -= (f u, perp(A_b s_R) . f u).
// Its Jacobians dQ/dq, dQ/dv and its derivative through the geometry (the
// attachments and the free length L0) come from forward-mode dual numbers
// of that one formula; its potential energy is k (L - L0)^2 / 2.
#pragma once

#include <cmath>

#include <unsupported/Eigen/AutoDiff>

#include "multibody/elements/body_frames.hpp"

namespace mechsynth::multibody {

struct SpringDamperForce {
  int ba = -1, bb = -1;  ///< moving bodies (-1: ground)
  int aa = 0, ab = 0;    ///< attachments of P and R
  double k = 0.0, c = 0.0;
  int index = 0;  ///< its number among the springs (geometry's free_length)

  /// dQ of (Q_a, Q_b) by (q_a, q_b, v_a, v_b, s_P, s_R, L0): 6 x 17.
  using Derivatives = Eigen::Matrix<double, 6, 17>;

  SpringDamperForce(const Model& m, const SpringDamper& s, int spring_index)
      : ba(movingBody(s.body_a)), bb(movingBody(s.body_b)), aa(m.attachment(s.body_a, s.a)),
        ab(m.attachment(s.body_b, s.b)), k(s.stiffness), c(s.damping), index(spring_index) {}

  /// The formula, for one pair of bodies' coordinates (ground: zeros).
  template <class S>
  void kernel(const S* qa, const S* qb, const S* va, const S* vb, const Vec2<S>& sa, const Vec2<S>& sb,
              const S& L0, S* Qa, S* Qb) const {
    using std::cos, std::sin, std::sqrt;
    const S ca = cos(qa[2]), sna = sin(qa[2]), cb = cos(qb[2]), snb = sin(qb[2]);
    const Vec2<S> a(ca * sa.x() - sna * sa.y(), sna * sa.x() + ca * sa.y());
    const Vec2<S> b(cb * sb.x() - snb * sb.y(), snb * sb.x() + cb * sb.y());
    const Vec2<S> d = Vec2<S>(qb[0], qb[1]) + b - Vec2<S>(qa[0], qa[1]) - a;
    const Vec2<S> dd = Vec2<S>(vb[0], vb[1]) + vb[2] * Vec2<S>(-b.y(), b.x()) - Vec2<S>(va[0], va[1]) -
                       va[2] * Vec2<S>(-a.y(), a.x());
    const S L = sqrt(d.x() * d.x() + d.y() * d.y());
    const Vec2<S> u = d / L;
    const S f = k * (L - L0) + c * u.dot(dd);
    const Vec2<S> F = f * u;
    Qa[0] = F.x();
    Qa[1] = F.y();
    Qa[2] = -a.y() * F.x() + a.x() * F.y();
    Qb[0] = -F.x();
    Qb[1] = -F.y();
    Qb[2] = b.y() * F.x() - b.x() * F.y();
  }

  /// Q(q, v), added to out (nq).
  template <class S>
  void addQ(const GeometryT<S>& g, const S* q, const S* v, S* out) const {
    const S zero3[3] = {S(0.0), S(0.0), S(0.0)};
    const S* qa = ba >= 0 ? q + 3 * ba : zero3;
    const S* qb = bb >= 0 ? q + 3 * bb : zero3;
    const S* va = ba >= 0 ? v + 3 * ba : zero3;
    const S* vb = bb >= 0 ? v + 3 * bb : zero3;
    S Qa[3], Qb[3];
    kernel(qa, qb, va, vb, g.s[static_cast<size_t>(aa)], g.s[static_cast<size_t>(ab)],
           g.free_length[static_cast<size_t>(index)], Qa, Qb);
    for (int r = 0; r < 3; ++r) {
      if (ba >= 0) out[3 * ba + r] += Qa[r];
      if (bb >= 0) out[3 * bb + r] += Qb[r];
    }
  }

  /// Every derivative of (Q_a, Q_b) at (q, v) -> d.
  void derivatives(const GeometryT<double>& g, const double* q, const double* v, Derivatives& d) const {
    using D17 = Eigen::AutoDiffScalar<Eigen::Matrix<double, 17, 1>>;
    auto var = [](double x, int i) { return D17(x, 17, i); };
    D17 qa[3], qb[3], va[3], vb[3];
    for (int r = 0; r < 3; ++r) {
      qa[r] = var(ba >= 0 ? q[3 * ba + r] : 0.0, r);
      qb[r] = var(bb >= 0 ? q[3 * bb + r] : 0.0, 3 + r);
      va[r] = var(ba >= 0 ? v[3 * ba + r] : 0.0, 6 + r);
      vb[r] = var(bb >= 0 ? v[3 * bb + r] : 0.0, 9 + r);
    }
    const auto& sa = g.s[static_cast<size_t>(aa)];
    const auto& sb = g.s[static_cast<size_t>(ab)];
    const Vec2<D17> sad(var(sa.x(), 12), var(sa.y(), 13)), sbd(var(sb.x(), 14), var(sb.y(), 15));
    const D17 L0 = var(g.free_length[static_cast<size_t>(index)], 16);
    D17 Qa[3], Qb[3];
    kernel(qa, qb, va, vb, sad, sbd, L0, Qa, Qb);
    for (int r = 0; r < 3; ++r) {
      d.row(r) = Qa[r].derivatives().transpose();
      d.row(3 + r) = Qb[r].derivatives().transpose();
    }
  }

  /// f(row, col, dQ/dq) and f(row, nq + col, dQ/dv) for its non-zeros.
  template <class F>
  void forEachJacobian(const GeometryT<double>& g, const double* q, const double* v, int nq, F&& f) const {
    Derivatives d;  // rows Qa, Qb; cols qa qb va vb sa sb L0
    derivatives(g, q, v, d);
    const int body[2] = {ba, bb};
    for (int r = 0; r < 6; ++r) {
      if (body[r / 3] < 0) continue;
      const int row = 3 * body[r / 3] + r % 3;
      for (int col = 0; col < 12; ++col) {
        const int b = body[(col % 6) / 3];
        if (b < 0) continue;
        f(row, (col < 6 ? 0 : nq) + 3 * b + col % 3, d(r, col));
      }
    }
  }

  /// dQ/dp_k through the attachments and the free length, added to out (nq).
  void addQ_p(const Geometry& g, const double* q, const double* v, int kp, double* out) const {
    Derivatives d;
    derivatives(g.value, q, v, d);
    Eigen::Matrix<double, 5, 1> dg;
    dg << g.s_p(2 * aa, kp), g.s_p(2 * aa + 1, kp), g.s_p(2 * ab, kp), g.s_p(2 * ab + 1, kp),
        g.length_p(static_cast<Eigen::Index>(index), kp);
    const Eigen::Matrix<double, 6, 1> dQ = d.rightCols<5>() * dg;
    for (int r = 0; r < 3; ++r) {
      if (ba >= 0) out[3 * ba + r] += dQ(r);
      if (bb >= 0) out[3 * bb + r] += dQ(3 + r);
    }
  }

  /// k (L - L0)^2 / 2 at q [force unit * length unit].
  double potentialEnergy(const GeometryT<double>& g, const double* q) const {
    auto world = [&](int b, int att) -> Vec2<double> {
      const auto& s = g.s[static_cast<size_t>(att)];
      if (b < 0) return s;
      const double cs = std::cos(q[3 * b + 2]), sn = std::sin(q[3 * b + 2]);
      return Vec2<double>(q[3 * b] + cs * s.x() - sn * s.y(), q[3 * b + 1] + sn * s.x() + cs * s.y());
    };
    const double L = (world(bb, ab) - world(ba, aa)).norm();
    const double L0 = g.free_length[static_cast<size_t>(index)];
    return 0.5 * k * (L - L0) * (L - L0);
  }
};

}  // namespace mechsynth::multibody
