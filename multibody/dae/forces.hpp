// Applied forces as generalised forces Q(q, v) in centroidal absolute
// coordinates (dynamic analysis: each body frame sits at its centre of mass,
// so M = diag(m, m, J) is constant):
//   gravity  Q_b += (m g, 0);   torque  Q_phi_b += tau;
//   spring-damper between P on body a and R on body b, d = r_R - r_P, L = |d|,
//   u = d / L, tension f = k (L - L0) + c dL/dt:
//     Q_a += (f u, perp(A_a s_P) . f u),  Q_b -= (f u, perp(A_b s_R) . f u).
// The spring's Jacobians come from forward-mode dual numbers of that formula.
#pragma once

#include <vector>

#include "multibody/model/geometry.hpp"

namespace mechsynth::multibody {

class Forces {
 public:
  explicit Forces(const Model& model);

  /// Diagonal of the mass matrix (nq).
  const Eigen::VectorXd& massDiagonal() const { return mass_; }

  /// Q(q, v) -> out (nq), templated so that initial conditions can be differentiated.
  template <class S>
  void generalized(const GeometryT<S>& g, const S* q, const S* v, S* out) const;
  /// The springs' part of Q, added to out (valid for any body frames).
  template <class S>
  void addSprings(const GeometryT<S>& g, const S* q, const S* v, S* out) const;
  /// f(row, col, dQ/dq) and f(row, nq + col, dQ/dv) for the springs' non-zeros.
  template <class F>
  void forEachJacobian(const GeometryT<double>& g, const double* q, const double* v, F&& f) const;
  /// dQ/dp_k through the geometry, added to out (nq).
  void addQ_p(const Geometry& g, const double* q, const double* v, int k, double* out) const;

  double kineticEnergy(const double* v) const;
  double potentialEnergy(const GeometryT<double>& g, const double* q) const;

 private:
  struct Spring {
    int ba, bb, aa, ab;  // moving bodies (-1 ground) and attachments
    double k, c;
  };
  template <class S>
  void springKernel(const Spring& sp, const S* qa, const S* qb, const S* va, const S* vb, const Vec2<S>& sa,
                    const Vec2<S>& sb, const S& L0, S* Qa, S* Qb) const;
  void springDerivatives(const GeometryT<double>& g, size_t index, const double* q, const double* v,
                         Eigen::Matrix<double, 6, 17>& d) const;

  int nq_ = 0;
  Eigen::VectorXd mass_;     // (nq) diag(M)
  Eigen::VectorXd gravity_;  // (nq) constant part of Q
  Eigen::VectorXd torque_;   // (nq)
  std::vector<Spring> springs_;
};

template <class S>
void Forces::springKernel(const Spring& sp, const S* qa, const S* qb, const S* va, const S* vb, const Vec2<S>& sa,
                          const Vec2<S>& sb, const S& L0, S* Qa, S* Qb) const {
  using std::cos, std::sin, std::sqrt;
  const S ca = cos(qa[2]), sna = sin(qa[2]), cb = cos(qb[2]), snb = sin(qb[2]);
  const Vec2<S> a(ca * sa.x() - sna * sa.y(), sna * sa.x() + ca * sa.y());
  const Vec2<S> b(cb * sb.x() - snb * sb.y(), snb * sb.x() + cb * sb.y());
  const Vec2<S> d = Vec2<S>(qb[0], qb[1]) + b - Vec2<S>(qa[0], qa[1]) - a;
  const Vec2<S> dd = Vec2<S>(vb[0], vb[1]) + vb[2] * Vec2<S>(-b.y(), b.x()) - Vec2<S>(va[0], va[1]) -
                     va[2] * Vec2<S>(-a.y(), a.x());
  const S L = sqrt(d.x() * d.x() + d.y() * d.y());
  const Vec2<S> u = d / L;
  const S f = sp.k * (L - L0) + sp.c * u.dot(dd);
  const Vec2<S> F = f * u;
  Qa[0] = F.x();
  Qa[1] = F.y();
  Qa[2] = -a.y() * F.x() + a.x() * F.y();
  Qb[0] = -F.x();
  Qb[1] = -F.y();
  Qb[2] = b.y() * F.x() - b.x() * F.y();
}

template <class S>
void Forces::generalized(const GeometryT<S>& g, const S* q, const S* v, S* out) const {
  for (int k = 0; k < nq_; ++k) out[k] = S(gravity_(k) + torque_(k));
  addSprings(g, q, v, out);
}

template <class S>
void Forces::addSprings(const GeometryT<S>& g, const S* q, const S* v, S* out) const {
  const S zero3[3] = {S(0.0), S(0.0), S(0.0)};
  for (size_t n = 0; n < springs_.size(); ++n) {
    const auto& sp = springs_[n];
    const S* qa = sp.ba >= 0 ? q + 3 * sp.ba : zero3;
    const S* qb = sp.bb >= 0 ? q + 3 * sp.bb : zero3;
    const S* va = sp.ba >= 0 ? v + 3 * sp.ba : zero3;
    const S* vb = sp.bb >= 0 ? v + 3 * sp.bb : zero3;
    S Qa[3], Qb[3];
    springKernel(sp, qa, qb, va, vb, g.s[static_cast<size_t>(sp.aa)], g.s[static_cast<size_t>(sp.ab)],
                 g.free_length[n], Qa, Qb);
    for (int c = 0; c < 3; ++c) {
      if (sp.ba >= 0) out[3 * sp.ba + c] += Qa[c];
      if (sp.bb >= 0) out[3 * sp.bb + c] += Qb[c];
    }
  }
}

template <class F>
void Forces::forEachJacobian(const GeometryT<double>& g, const double* q, const double* v, F&& f) const {
  Eigen::Matrix<double, 6, 17> d;  // rows Qa, Qb; cols qa qb va vb sa sb L0
  for (size_t n = 0; n < springs_.size(); ++n) {
    const auto& sp = springs_[n];
    springDerivatives(g, n, q, v, d);
    const int body[2] = {sp.ba, sp.bb};
    for (int r = 0; r < 6; ++r) {
      if (body[r / 3] < 0) continue;
      const int row = 3 * body[r / 3] + r % 3;
      for (int c = 0; c < 12; ++c) {
        const int b = body[(c % 6) / 3];
        if (b < 0) continue;
        f(row, (c < 6 ? 0 : nq_) + 3 * b + c % 3, d(r, c));
      }
    }
  }
}

}  // namespace mechsynth::multibody
