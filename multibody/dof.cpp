#include "multibody/dof.hpp"

#include <cmath>

#include <Eigen/Dense>

namespace mechsynth::multibody {

Eigen::MatrixXd constraintJacobian(const Constraints& c, const GeometryT<double>& g, const double* q) {
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(c.nc(), c.nq());
  Frames<double> f;
  c.frames(q, f);
  c.forEachPhiq(g, f, [&](int r, int k, double v) { J(r, k) += v; });
  return J;
}

double normalisedDeterminant(Eigen::MatrixXd a) {
  const Eigen::Index n = a.rows();
  double rows = 1.0;
  for (Eigen::Index r = 0; r < n; ++r) rows *= a.row(r).norm();
  if (!(rows > 0.0)) return 0.0;
  // LU with partial pivoting in plain loops: the matrices are small, and
  // Eigen's blocked LU costs more in allocations than in arithmetic.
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
  return det / rows;
}

DofReport analyseDof(const Constraints& c, const GeometryT<double>& g, double tolerance) {
  DofReport rep;
  rep.nq = c.nq();
  rep.nc = c.nc();
  const Eigen::MatrixXd J = constraintJacobian(c, g, g.q0.data());
  // Greedy row selection: a row is redundant if it lies (numerically) in the
  // span of the rows kept before it. Orthogonalise each row against the kept ones.
  // The kept rows' orthonormal directions are the first `kept` columns of one
  // matrix (every run starts here: no allocation per row).
  Eigen::MatrixXd basis(rep.nq, std::min(rep.nc, rep.nq));
  Eigen::VectorXd v(rep.nq);
  Eigen::Index kept = 0;
  const double scale = std::max(1.0, J.cwiseAbs().maxCoeff());
  for (int r = 0; r < rep.nc; ++r) {
    v = J.row(r).transpose();
    const double norm0 = v.norm();
    for (Eigen::Index b = 0; b < kept; ++b) v -= basis.col(b).dot(v) * basis.col(b);
    if (v.norm() <= tolerance * std::max(norm0, scale) || kept == basis.cols()) {
      rep.redundant.push_back(r);
    } else {
      basis.col(kept++) = v.normalized();
    }
  }
  rep.rank = static_cast<int>(kept);
  rep.dof = rep.nq - rep.rank;
  return rep;
}

double singularityMeasure(const Constraints& c, const GeometryT<double>& g, const double* q) {
  Eigen::MatrixXd J = constraintJacobian(c, g, q);
  if (J.rows() == J.cols()) return std::abs(normalisedDeterminant(std::move(J)));
  for (Eigen::Index r = 0; r < J.rows(); ++r) {
    const double n = J.row(r).norm();
    if (n > 0.0) J.row(r) /= n;
  }
  const Eigen::MatrixXd G = J * J.transpose();
  return std::sqrt(std::max(0.0, G.ldlt().vectorD().prod()));
}

}  // namespace mechsynth::multibody
