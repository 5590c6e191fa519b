#include "multibody/dof.hpp"

#include <Eigen/Dense>

namespace mechsynth::multibody {

namespace {
Eigen::MatrixXd denseJacobian(const Constraints& c, const GeometryT<double>& g, const double* q) {
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(c.nc(), c.nq());
  Frames<double> f;
  c.frames(q, f);
  c.forEachPhiq(g, f, [&](int r, int k, double v) { J(r, k) += v; });
  return J;
}
}  // namespace

DofReport analyseDof(const Constraints& c, const GeometryT<double>& g, double tolerance) {
  DofReport rep;
  rep.nq = c.nq();
  rep.nc = c.nc();
  const Eigen::MatrixXd J = denseJacobian(c, g, g.q0.data());
  // Greedy row selection: a row is redundant if it lies (numerically) in the
  // span of the rows kept before it. Orthogonalise each row against the kept ones.
  std::vector<Eigen::VectorXd> basis;
  const double scale = std::max(1.0, J.cwiseAbs().maxCoeff());
  for (int r = 0; r < rep.nc; ++r) {
    Eigen::VectorXd v = J.row(r).transpose();
    const double norm0 = v.norm();
    for (const auto& b : basis) v -= b.dot(v) * b;
    if (v.norm() <= tolerance * std::max(norm0, scale)) {
      rep.redundant.push_back(r);
    } else {
      basis.push_back(v.normalized());
    }
  }
  rep.rank = static_cast<int>(basis.size());
  rep.dof = rep.nq - rep.rank;
  return rep;
}

double singularityMeasure(const Constraints& c, const GeometryT<double>& g, const double* q) {
  Eigen::MatrixXd J = denseJacobian(c, g, q);
  for (Eigen::Index r = 0; r < J.rows(); ++r) {
    const double n = J.row(r).norm();
    if (n > 0.0) J.row(r) /= n;
  }
  if (J.rows() == J.cols()) return std::abs(J.partialPivLu().determinant());
  const Eigen::MatrixXd G = J * J.transpose();
  return std::sqrt(std::max(0.0, G.ldlt().vectorD().prod()));
}

}  // namespace mechsynth::multibody
