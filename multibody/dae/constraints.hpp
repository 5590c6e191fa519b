// Constraint equations Phi(q, t) = 0 in absolute planar coordinates.
//
//   revolute at point P between bodies i and j (ground: r = 0, A = I, s = P0):
//     Phi = r_i + A(phi_i) s_i - r_j - A(phi_j) s_j                (2 rows)
//   driver of body j relative to body i (i = ground for an absolute angle):
//     Phi = phi_j - phi_i - theta0 - (f(t) - f(0))                 (1 row)
//
// With a = A s and perp(x, y) = (-y, x), dA/dphi s = perp(a), so
//   Phi_q   = [I, perp(a_i)] for body i and [-I, -perp(a_j)] for body j,
//   gamma   = -(Phi_q v)_q v - Phi_tt = w_i^2 a_i - w_j^2 a_j (revolute), f''(t) (driver).
// Every function visits the non-zeros in one fixed order, so the same code
// fills a dense matrix, a sparse pattern or a matrix-vector product.
#pragma once

#include <vector>

#include "multibody/model/geometry.hpp"

namespace mechsynth::multibody {

/// (cos phi, sin phi) of each moving body: computed once per evaluation.
template <class S>
using Frames = std::vector<Vec2<S>>;

class Constraints {
 public:
  explicit Constraints(const Model& model);

  /// The rotations of the moving bodies at q, for the functions below.
  template <class S>
  void frames(const S* q, Frames<S>& out) const;

  int nq() const { return nq_; }
  int nc() const { return nc_; }

  /// Phi(q, t) -> out (nc).
  template <class S>
  void phi(const GeometryT<S>& g, const S* q, const Frames<S>& f, double t, S* out) const;
  /// Calls f(row, col, value) for every structural non-zero of Phi_q.
  template <class S, class F>
  void forEachPhiq(const GeometryT<S>& g, const Frames<S>& fr, F&& f) const;
  /// Phi_t(t) -> out (nc).
  void phiT(double t, double* out) const;
  /// gamma = Phi_q qdd (acceleration right-hand side) -> out (nc).
  template <class S>
  void gamma(const GeometryT<S>& g, const Frames<S>& fr, const S* v, double t, S* out) const;

  /// f(row, col, value) for d(Phi_q v)/dq (only angle columns).
  template <class F>
  void forEachPhiqV_q(const GeometryT<double>& g, const Frames<double>& fr, const double* v, F&& f) const;
  /// f(row, col, value) for d(Phi_q^T lambda)/dq (only angle rows and columns).
  template <class F>
  void forEachPhiqTL_q(const GeometryT<double>& g, const Frames<double>& fr, const double* lambda, F&& f) const;

  /// Derivatives with respect to sensitivity parameter k through the geometry:
  /// Phi_p (nc), (Phi_q v)_p (nc) and (Phi_q^T lambda)_p (nq), each added to out.
  void addPhi_p(const Geometry& g, const Frames<double>& fr, int k, double* out) const;
  /// Phi_q dq/dp + Phi_p for all ns sensitivity parameters at once (the
  /// kinematic sensitivity residual), both row by row: dq (nq x ns), in
  /// dq[c ns + k] = d q_c / d p_k; out (nc x ns), overwritten.
  void sensitivityResidual(const Geometry& g, const Frames<double>& fr, int ns, const double* dq, double* out) const;
  void addPhiqV_p(const Geometry& g, const Frames<double>& fr, const double* v, int k, double* out) const;
  void addPhiqTL_p(const Geometry& g, const Frames<double>& fr, const double* lambda, int k, double* out) const;

  /// Driven angle of driver d at time t [rad].
  double driverAngle(const GeometryT<double>& g, int d, double t) const;

  /// Revolute joints (rows 2 r, 2 r + 1) and drivers (rows 2 R + d), in row order.
  struct Rev {
    int bi, bj;  // moving-body index (0-based, q offset 3*b) or -1 for ground
    int ai, aj;  // attachment indices
  };
  struct Drv {
    int bi, bj;
    MotionLaw law;
    double f0 = 0.0;  ///< law(0), which every Phi would otherwise evaluate again
  };
  const std::vector<Rev>& revolutes() const { return rev_; }
  const std::vector<Drv>& drivers() const { return drv_; }

 private:
  template <class S>
  static Vec2<S> rotate(const Frames<S>& f, int b, const Vec2<S>& s);

  int nq_ = 0, nc_ = 0;
  std::vector<Rev> rev_;
  std::vector<Drv> drv_;
};

// ---------------------------------------------------------------------------

template <class S>
void Constraints::frames(const S* q, Frames<S>& out) const {
  using std::cos, std::sin;
  out.resize(static_cast<size_t>(nq_ / 3));
  for (int b = 0; b < nq_ / 3; ++b) out[static_cast<size_t>(b)] = Vec2<S>(cos(q[3 * b + 2]), sin(q[3 * b + 2]));
}

template <class S>
Vec2<S> Constraints::rotate(const Frames<S>& f, int b, const Vec2<S>& s) {
  if (b < 0) return s;
  const S& c = f[static_cast<size_t>(b)].x();
  const S& sn = f[static_cast<size_t>(b)].y();
  return Vec2<S>(c * s.x() - sn * s.y(), sn * s.x() + c * s.y());
}

template <class S>
void Constraints::phi(const GeometryT<S>& g, const S* q, const Frames<S>& f, double t, S* out) const {
  int r = 0;
  for (const auto& j : rev_) {
    Vec2<S> d = rotate(f, j.bi, g.s[static_cast<size_t>(j.ai)]) - rotate(f, j.bj, g.s[static_cast<size_t>(j.aj)]);
    if (j.bi >= 0) d += Vec2<S>(q[3 * j.bi], q[3 * j.bi + 1]);
    if (j.bj >= 0) d -= Vec2<S>(q[3 * j.bj], q[3 * j.bj + 1]);
    out[r++] = d.x();
    out[r++] = d.y();
  }
  for (size_t k = 0; k < drv_.size(); ++k) {
    const auto& d = drv_[k];
    S v = S(-g.driver_offset[k] - (d.law.derivative(0, t) - d.f0));
    if (d.bj >= 0) v += q[3 * d.bj + 2];
    if (d.bi >= 0) v -= q[3 * d.bi + 2];
    out[r++] = v;
  }
}

template <class S, class F>
void Constraints::forEachPhiq(const GeometryT<S>& g, const Frames<S>& fr, F&& f) const {
  int r = 0;
  for (const auto& j : rev_) {
    if (j.bi >= 0) {
      const Vec2<S> a = rotate(fr, j.bi, g.s[static_cast<size_t>(j.ai)]);
      f(r, 3 * j.bi, S(1.0));
      f(r, 3 * j.bi + 2, S(-a.y()));
      f(r + 1, 3 * j.bi + 1, S(1.0));
      f(r + 1, 3 * j.bi + 2, a.x());
    }
    if (j.bj >= 0) {
      const Vec2<S> a = rotate(fr, j.bj, g.s[static_cast<size_t>(j.aj)]);
      f(r, 3 * j.bj, S(-1.0));
      f(r, 3 * j.bj + 2, a.y());
      f(r + 1, 3 * j.bj + 1, S(-1.0));
      f(r + 1, 3 * j.bj + 2, S(-a.x()));
    }
    r += 2;
  }
  for (const auto& d : drv_) {
    if (d.bj >= 0) f(r, 3 * d.bj + 2, S(1.0));
    if (d.bi >= 0) f(r, 3 * d.bi + 2, S(-1.0));
    ++r;
  }
}

template <class S>
void Constraints::gamma(const GeometryT<S>& g, const Frames<S>& fr, const S* v, double t, S* out) const {
  int r = 0;
  for (const auto& j : rev_) {
    Vec2<S> gm(S(0.0), S(0.0));
    if (j.bi >= 0) gm += v[3 * j.bi + 2] * v[3 * j.bi + 2] * rotate(fr, j.bi, g.s[static_cast<size_t>(j.ai)]);
    if (j.bj >= 0) gm -= v[3 * j.bj + 2] * v[3 * j.bj + 2] * rotate(fr, j.bj, g.s[static_cast<size_t>(j.aj)]);
    out[r++] = gm.x();
    out[r++] = gm.y();
  }
  for (const auto& d : drv_) out[r++] = S(d.law.derivative(2, t));
}

template <class F>
void Constraints::forEachPhiqV_q(const GeometryT<double>& g, const Frames<double>& fr, const double* v, F&& f) const {
  int r = 0;
  for (const auto& j : rev_) {
    // d/dphi of w perp(a) = -w a
    if (j.bi >= 0) {
      const Vec2<double> a = rotate(fr, j.bi, g.s[static_cast<size_t>(j.ai)]);
      const double w = v[3 * j.bi + 2];
      f(r, 3 * j.bi + 2, -w * a.x());
      f(r + 1, 3 * j.bi + 2, -w * a.y());
    }
    if (j.bj >= 0) {
      const Vec2<double> a = rotate(fr, j.bj, g.s[static_cast<size_t>(j.aj)]);
      const double w = v[3 * j.bj + 2];
      f(r, 3 * j.bj + 2, w * a.x());
      f(r + 1, 3 * j.bj + 2, w * a.y());
    }
    r += 2;
  }
}

template <class F>
void Constraints::forEachPhiqTL_q(const GeometryT<double>& g, const Frames<double>& fr, const double* lambda, F&& f) const {
  int r = 0;
  for (const auto& j : rev_) {
    // angle row of body i: perp(a_i) . l, derivative -a_i . l; body j: the opposite
    const Vec2<double> l(lambda[r], lambda[r + 1]);
    if (j.bi >= 0) {
      const Vec2<double> a = rotate(fr, j.bi, g.s[static_cast<size_t>(j.ai)]);
      f(3 * j.bi + 2, 3 * j.bi + 2, -a.dot(l));
    }
    if (j.bj >= 0) {
      const Vec2<double> a = rotate(fr, j.bj, g.s[static_cast<size_t>(j.aj)]);
      f(3 * j.bj + 2, 3 * j.bj + 2, a.dot(l));
    }
    r += 2;
  }
}

}  // namespace mechsynth::multibody
