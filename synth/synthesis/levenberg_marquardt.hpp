// Levenberg-Marquardt (Marquardt's diagonal scaling) for least squares on a
// box: with the exact Jacobian of the residuals it needs a handful of
// evaluations where a general method needs dozens.
#pragma once

#include <functional>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "mechsynth/synth/synthesis/synthesis_stop.hpp"

namespace mechsynth::synth {

/// A least-squares problem on a box: the residuals at x (and their Jacobian
/// when asked), false where x is singular.
struct BoxLeastSquares {
  std::vector<double> lower, upper;
  std::function<bool(const std::vector<double>& x, Eigen::VectorXd& r, Eigen::MatrixXd* J)> residuals;
  bool geodesic = false;  ///< bend each step along the valley (a path's valleys are curved)
};

/// LM from x on the unit box, each trial projected onto it; a singular trial
/// is rejected like a worse one. x becomes the result; returns its cost
/// |r|^2, or nothing if the start itself is singular.
std::optional<double> levenbergMarquardt(const BoxLeastSquares& problem, std::vector<double>& x, int evals,
                                         double stopRmse, StageStop& termination);

}  // namespace mechsynth::synth
