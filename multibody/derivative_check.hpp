// Derivative checks as a feature (after Ceres' GradientChecker): the
// sensitivities of the output points from IDAS against central differences
// of whole runs.
#pragma once

#include <string>
#include <vector>

#include "multibody/simulator.hpp"

namespace mechsynth::multibody {

struct DerivativeCheck {
  std::vector<std::string> parameters;
  std::vector<double> max_abs_error;  ///< per parameter, max over samples and outputs
  double max_abs = 0.0;               ///< over all parameters
  double jacobian_norm = 0.0;         ///< max |d point / d p| over everything
  double relative() const { return max_abs / std::max(jacobian_norm, 1e-300); }
  bool ok = false;                    ///< every run completed
  std::string report() const;
};

/// Central differences with step h_k = relative_step * max(1, |p_k|, range width of p_k).
DerivativeCheck checkDerivatives(const Model& model, std::span<const double> p, SimulatorOptions options,
                                 double relative_step = 1e-5);

}  // namespace mechsynth::multibody
