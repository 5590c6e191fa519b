#include "mechsynth/multibody/dae/fold.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/LU>

#include "mechsynth/multibody/dae/dof.hpp"

namespace mechsynth::multibody {

FoldPoint locateFold(const Constraints& c, const GeometryT<double>& g, const double* q0, double t0, double max_dt,
                     int max_iterations) {
  FoldPoint out;
  const int n = c.nq();
  if (c.nc() != n) return out;
  Eigen::VectorXd q = Eigen::Map<const Eigen::VectorXd>(q0, n), qh(n);
  double t = t0;
  Frames<double> frames;
  Eigen::MatrixXd K(n + 1, n + 1);
  Eigen::VectorXd G(n + 1), phit(n);
  // sigma(q) = det Phi_q / prod |rows|, signed
  auto sigma = [&](const Eigen::VectorXd& at) { return normalisedDeterminant(constraintJacobian(c, g, at.data())); };
  for (int it = 1; it <= max_iterations; ++it) {
    K.topLeftCorner(n, n) = constraintJacobian(c, g, q.data());
    const double s = normalisedDeterminant(K.topLeftCorner(n, n));
    c.frames(q.data(), frames);
    c.phi(g, q.data(), frames, t, G.data());
    G(n) = s;
    c.phiT(t, phit.data());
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
      K(n, j) = (sigma(qh) - s) / h;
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
