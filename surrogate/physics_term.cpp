#include "mechsynth/surrogate/physics_term.hpp"

#include <vector>

namespace mechsynth::surrogate {

bool physicsLoss(const PhysicsTerm& term, std::span<const double> u, std::span<const double> lower,
                 std::span<const double> upper, std::span<const float> target, double scale, double& loss,
                 Eigen::VectorXd& grad, std::string* why) {
  const size_t P = u.size();
  thread_local std::vector<double> p;
  thread_local PhysicsEvaluation e;
  thread_local Eigen::VectorXd r;
  p.resize(P);
  for (size_t j = 0; j < P; ++j) p[j] = lower[j] + u[j] * (upper[j] - lower[j]);
  term.evaluate(p, e);
  if (!e.valid || e.trajectory.size() != static_cast<Eigen::Index>(target.size())) {
    if (why) *why = e.valid ? "trajectory size differs from the target" : e.reason;
    return false;
  }
  const auto n = static_cast<Eigen::Index>(target.size());
  const double T = static_cast<double>(n / 2);
  r.resize(n);
  for (Eigen::Index k = 0; k < n; ++k) r(k) = e.trajectory(k) - static_cast<double>(target[static_cast<size_t>(k)]);
  loss = r.squaredNorm() / (T * scale * scale);
  grad.noalias() = (2.0 / (T * scale * scale)) * (e.jacobian.transpose() * r);
  for (size_t j = 0; j < P; ++j) grad(static_cast<Eigen::Index>(j)) *= upper[j] - lower[j];
  return true;
}

}  // namespace mechsynth::surrogate
