#include "multibody/fold.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/LU>

namespace mechsynth::multibody {

namespace {

struct Workspace {
  Eigen::MatrixXd J, lu;
  Frames<double> frames;
};

/// det A by LU with partial pivoting, in place (A is small: plain loops
/// beat Eigen's blocked LU and its allocations, 2n + 1 of them per step).
double determinant(Eigen::MatrixXd& a) {
  const Eigen::Index n = a.rows();
  double det = 1.0;
  for (Eigen::Index k = 0; k < n; ++k) {
    Eigen::Index p = k;
    for (Eigen::Index i = k + 1; i < n; ++i)
      if (std::abs(a(i, k)) > std::abs(a(p, k))) p = i;
    if (a(p, k) == 0.0) return 0.0;
    if (p != k) a.row(k).swap(a.row(p)), det = -det;
    det *= a(k, k);
    const double inv = 1.0 / a(k, k);
    for (Eigen::Index j = k + 1; j < n; ++j) {
      const double f = a(k, j) * inv;
      if (f == 0.0) continue;
      for (Eigen::Index i = k + 1; i < n; ++i) a(i, j) -= a(i, k) * f;
    }
  }
  return det;
}

/// sigma(q) = det Phi_q / prod |rows| (signed); leaves Phi_q(q) in w.J.
double sigma(const Constraints& c, const GeometryT<double>& g, const Eigen::VectorXd& q, Workspace& w) {
  w.J.setZero(c.nc(), c.nq());
  c.frames(q.data(), w.frames);
  c.forEachPhiq(g, w.frames, [&](int r, int k, double v) { w.J(r, k) += v; });
  double rows = 1.0;
  for (Eigen::Index r = 0; r < w.J.rows(); ++r) rows *= w.J.row(r).norm();
  if (!(rows > 0.0)) return 0.0;
  w.lu = w.J;
  return determinant(w.lu) / rows;
}

}  // namespace

FoldPoint locateFold(const Constraints& c, const GeometryT<double>& g, const double* q0, double t0, double max_dt,
                     int max_iterations) {
  FoldPoint out;
  const int n = c.nq();
  if (c.nc() != n) return out;
  Eigen::VectorXd q = Eigen::Map<const Eigen::VectorXd>(q0, n), qh(n);
  double t = t0;
  Workspace w, wh;
  Eigen::MatrixXd K(n + 1, n + 1);
  Eigen::VectorXd G(n + 1), phit(n);
  for (int it = 1; it <= max_iterations; ++it) {
    const double s = sigma(c, g, q, w);
    c.phi(g, q.data(), w.frames, t, G.data());
    G(n) = s;
    c.phiT(t, phit.data());
    K.topLeftCorner(n, n) = w.J;
    K.topRightCorner(n, 1) = phit;
    // d sigma / dq by forward differences: its error (1e-7 relative) only
    // slows Newton's quadratic convergence to a linear one of that rate.
    // Phi_q depends on the angles alone (it sees q only through the frames),
    // so only they are perturbed.
    for (int j = 0; j < n; ++j) {
      if (j % 3 != 2) {
        K(n, j) = 0.0;
        continue;
      }
      const double h = 1e-7 * std::max(1.0, std::abs(q(j)));
      qh = q;
      qh(j) += h;
      K(n, j) = (sigma(c, g, qh, wh) - s) / h;
    }
    K(n, n) = 0.0;
    const Eigen::VectorXd dz = K.partialPivLu().solve(-G);
    if (!dz.allFinite()) return out;
    q += dz.head(n);
    t += dz(n);
    if (!(std::abs(t - t0) <= max_dt)) return out;
    const double qscale = 1.0 + q.cwiseAbs().maxCoeff();
    if (std::abs(dz(n)) <= 1e-12 * (1.0 + std::abs(t)) && dz.head(n).cwiseAbs().maxCoeff() <= 1e-10 * qscale) {
      out.found = true;
      out.t = t;
      out.q = q;
      out.iterations = it;
      return out;
    }
  }
  return out;
}

}  // namespace mechsynth::multibody
