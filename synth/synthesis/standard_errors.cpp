#include "mechsynth/synth/synthesis/standard_errors.hpp"

#include <Eigen/Cholesky>
#include <cmath>

namespace mechsynth::synth {

std::optional<std::vector<double>> standardErrors(const TrajectoryObjective& f, std::span<const double> x) {
  if (f.timing() || f.requirementsAsked().any()) return std::nullopt;  // residuals that are no measurement's
  Eigen::VectorXd r;
  Eigen::MatrixXd J;
  if (!f.residuals(x, r, &J)) return std::nullopt;  // false where the motion does not complete
  const Eigen::Index m = r.size(), n = J.cols();
  if (m <= n) return std::nullopt;
  // r and J are the raw residuals' over sqrt(K) (K points): the factors cancel
  // in s^2 (J^T J)^-1 but for one K, so they are taken out first.
  const double K = static_cast<double>(f.target().size());
  const Eigen::MatrixXd Ju = std::sqrt(K) * J;
  const double s2 = K * r.squaredNorm() / static_cast<double>(m - n);
  const Eigen::LDLT<Eigen::MatrixXd> normal(Ju.transpose() * Ju);
  if (normal.info() != Eigen::Success || !(normal.vectorD().minCoeff() > 1e-14 * normal.vectorD().maxCoeff()))
    return std::nullopt;
  const Eigen::MatrixXd covariance = s2 * normal.solve(Eigen::MatrixXd::Identity(n, n));
  std::vector<double> out(static_cast<size_t>(n));
  for (Eigen::Index k = 0; k < n; ++k) out[static_cast<size_t>(k)] = std::sqrt(std::max(covariance(k, k), 0.0));
  return out;
}

}  // namespace mechsynth::synth
