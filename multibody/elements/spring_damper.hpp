// The point-to-point spring-damper between P on body a and R on body b, as a
// generalised force in centroidal absolute coordinates: with d = r_R - r_P,
// L = |d|, u = d / L and the tension f = k (L - L0) + c dL/dt,
//   Q_a += (f u, perp(A_a s_P) . f u),   Q_b -= (f u, perp(A_b s_R) . f u).
// Its Jacobians dQ/dq, dQ/dv and its derivative through the geometry (the
// attachments, the free length L0, the stiffness k and the damping c) come
// from forward-mode dual numbers of that one formula; its potential energy
// is k (L - L0)^2 / 2, the power it dissipates c (dL/dt)^2.
#pragma once

#include <cmath>

#include <Eigen/Core>  // before AutoDiff, which does not include it
#include <unsupported/Eigen/AutoDiff>

#include "mechsynth/multibody/elements/body_frames.hpp"

namespace mechsynth::multibody {

struct SpringDamperForce {
  int ba = -1, bb = -1;  ///< moving bodies (-1: ground)
  int aa = 0, ab = 0;    ///< attachments of P and R
  int index = 0;  ///< its number among the springs (geometry's free_length)
  int slot = 0;   ///< its stiffness's place among the physical values (its damping's: slot + 1)

  /// dQ of (Q_a, Q_b) by (q_a, q_b, v_a, v_b, s_P, s_R, L0, k, c): 6 x 19.
  using Derivatives = Eigen::Matrix<double, 6, 19>;

  SpringDamperForce(const Model& m, const SpringDamper& s, int spring_index)
      : ba(movingBody(s.body_a)), bb(movingBody(s.body_b)), aa(m.attachment(s.body_a, s.a)),
        ab(m.attachment(s.body_b, s.b)), index(spring_index), slot(m.physicalLayout().stiffness(spring_index)) {}

  template <class S>
  const S& stiffness(const GeometryT<S>& g) const { return g.physical[static_cast<size_t>(slot)]; }
  template <class S>
  const S& damping(const GeometryT<S>& g) const { return g.physical[static_cast<size_t>(slot + 1)]; }

  /// The formula, for one pair of bodies' coordinates (ground: zeros).
  template <class S>
  void kernel(const S* qa, const S* qb, const S* va, const S* vb, const Vec2<S>& sa, const Vec2<S>& sb,
              const S& L0, const S& k, const S& c, S* Qa, S* Qb) const {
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
    const S zero3[3] = {zeroLike(q[0]), zeroLike(q[0]), zeroLike(q[0])};
    const S* qa = ba >= 0 ? q + 3 * ba : zero3;
    const S* qb = bb >= 0 ? q + 3 * bb : zero3;
    const S* va = ba >= 0 ? v + 3 * ba : zero3;
    const S* vb = bb >= 0 ? v + 3 * bb : zero3;
    S Qa[3], Qb[3];
    kernel(qa, qb, va, vb, g.s[static_cast<size_t>(aa)], g.s[static_cast<size_t>(ab)],
           g.free_length[static_cast<size_t>(index)], stiffness(g), damping(g), Qa, Qb);
    for (int r = 0; r < 3; ++r) {
      if (ba >= 0) out[3 * ba + r] += Qa[r];
      if (bb >= 0) out[3 * bb + r] += Qb[r];
    }
  }

  /// Every derivative of (Q_a, Q_b) at (q, v) -> d.
  void derivatives(const GeometryT<double>& g, const double* q, const double* v, Derivatives& d) const {
    using D19 = Eigen::AutoDiffScalar<Eigen::Matrix<double, 19, 1>>;
    auto var = [](double x, int i) { return D19(x, 19, i); };
    D19 qa[3], qb[3], va[3], vb[3];
    for (int r = 0; r < 3; ++r) {
      qa[r] = var(ba >= 0 ? q[3 * ba + r] : 0.0, r);
      qb[r] = var(bb >= 0 ? q[3 * bb + r] : 0.0, 3 + r);
      va[r] = var(ba >= 0 ? v[3 * ba + r] : 0.0, 6 + r);
      vb[r] = var(bb >= 0 ? v[3 * bb + r] : 0.0, 9 + r);
    }
    const auto& sa = g.s[static_cast<size_t>(aa)];
    const auto& sb = g.s[static_cast<size_t>(ab)];
    const Vec2<D19> sad(var(sa.x(), 12), var(sa.y(), 13)), sbd(var(sb.x(), 14), var(sb.y(), 15));
    const D19 L0 = var(g.free_length[static_cast<size_t>(index)], 16);
    const D19 k = var(stiffness(g), 17), c = var(damping(g), 18);
    D19 Qa[3], Qb[3];
    kernel(qa, qb, va, vb, sad, sbd, L0, k, c, Qa, Qb);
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

  /// dQ/dp_k through the attachments, the free length, the stiffness and
  /// the damping, added to out (nq).
  void addQ_p(const Geometry& g, const double* q, const double* v, int kp, double* out) const {
    Derivatives d;
    derivatives(g.value, q, v, d);
    Eigen::Matrix<double, 7, 1> dg;
    dg << g.s_p(2 * aa, kp), g.s_p(2 * aa + 1, kp), g.s_p(2 * ab, kp), g.s_p(2 * ab + 1, kp),
        g.length_p(static_cast<Eigen::Index>(index), kp), g.physical_p(slot, kp), g.physical_p(slot + 1, kp);
    const Eigen::Matrix<double, 6, 1> dQ = d.rightCols<7>() * dg;
    for (int r = 0; r < 3; ++r) {
      if (ba >= 0) out[3 * ba + r] += dQ(r);
      if (bb >= 0) out[3 * bb + r] += dQ(3 + r);
    }
  }

  /// k (L - L0)^2 / 2 at q [force unit * length unit].
  double potentialEnergy(const GeometryT<double>& g, const double* q) const {
    const double L = (world(g, q, bb, ab) - world(g, q, ba, aa)).norm();
    const double L0 = g.free_length[static_cast<size_t>(index)];
    return 0.5 * stiffness(g) * (L - L0) * (L - L0);
  }
  /// The power the damper dissipates, c (dL/dt)^2 at (q, v) [force unit * length unit / s].
  double dissipatedPower(const GeometryT<double>& g, const double* q, const double* v) const {
    auto rate = [&](int b, int att) -> Vec2<double> {
      if (b < 0) return Vec2<double>::Zero();
      const Vec2<double> a = world(g, q, b, att) - Vec2<double>(q[3 * b], q[3 * b + 1]);
      return Vec2<double>(v[3 * b], v[3 * b + 1]) + v[3 * b + 2] * perp(a);
    };
    const Vec2<double> d = world(g, q, bb, ab) - world(g, q, ba, aa);
    const double Ldot = d.normalized().dot(rate(bb, ab) - rate(ba, aa));
    return damping(g) * Ldot * Ldot;
  }

 private:
  static Vec2<double> world(const GeometryT<double>& g, const double* q, int b, int att) {
    const auto& s = g.s[static_cast<size_t>(att)];
    if (b < 0) return s;
    const double cs = std::cos(q[3 * b + 2]), sn = std::sin(q[3 * b + 2]);
    return Vec2<double>(q[3 * b] + cs * s.x() - sn * s.y(), q[3 * b + 1] + sn * s.x() + cs * s.y());
  }
};

}  // namespace mechsynth::multibody
