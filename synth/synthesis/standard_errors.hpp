// How well a fit pins down its design variables: the standard errors of a
// least-squares estimate from the exact Jacobian of its residuals at the
// solution, the Gauss-Newton covariance s^2 (J^T J)^-1 with s^2 = SSE/(m - n)
// (m residuals, n variables). What a parameter identification reports beside
// its values: a stiffness fitted to a noisy motion is k +- its error.
#pragma once

#include <optional>
#include <span>
#include <vector>

#include "mechsynth/synth/synthesis/synthesis.hpp"

namespace mechsynth::synth {

/// Each design variable's standard error at x, for a timed target; nullopt
/// for a path (its instants are no measurement's) or with requirements
/// imposed (their residuals neither), a singular design, as
/// many variables as residuals or a Jacobian without full rank.
std::optional<std::vector<double>> standardErrors(const TrajectoryObjective& f, std::span<const double> x);

}  // namespace mechsynth::synth
