// The physics term of the loss (the paper's eq. 6), as an interface: given
// predicted parameters, the simulated trajectory and its Jacobian, or
// "invalid" with a reason. `synth` implements it with the multibody
// simulator; the surrogate library knows nothing of mechanisms.
#pragma once

#include <span>
#include <string>

#include <Eigen/Core>

namespace mechsynth::surrogate {

struct PhysicsEvaluation {
  bool valid = false;
  std::string reason;          ///< why not valid
  Eigen::VectorXd trajectory;  ///< (2T) x0 y0 x1 y1 ... [length]
  Eigen::MatrixXd jacobian;    ///< (2T x P) d trajectory / d parameters
};

class PhysicsTerm {
 public:
  virtual ~PhysicsTerm() = default;
  /// Thread-safe: the trainer calls it from several threads at once. `out`
  /// is overwritten; its buffers are reused (one trajectory and Jacobian per
  /// sample and epoch would otherwise be allocated and freed).
  virtual void evaluate(std::span<const double> parameters, PhysicsEvaluation& out) const = 0;
  PhysicsEvaluation evaluate(std::span<const double> parameters) const {
    PhysicsEvaluation e;
    evaluate(parameters, e);
    return e;
  }
};

/// One sample's physics loss and its gradient with respect to the network's
/// normalised outputs u (p = lower + u (upper - lower)):
///   L = mean_k |E_k - Ehat_k|^2 / scale^2,
///   dL/du_j = 2 / (T scale^2) sum_k (Ehat_k - E_k) . dEhat_k/dp_j (upper_j - lower_j).
/// Invalid predictions: returns false and leaves loss and gradient alone (the
/// trainer falls back to the data term for that sample and counts it).
bool physicsLoss(const PhysicsTerm& term, std::span<const double> u, std::span<const double> lower,
                 std::span<const double> upper, std::span<const float> target, double scale, double& loss,
                 Eigen::VectorXd& grad, std::string* why = nullptr);

}  // namespace mechsynth::surrogate
