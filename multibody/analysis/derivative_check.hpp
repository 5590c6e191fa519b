// Derivative checks as a feature (after Ceres' GradientChecker): the
// sensitivities of the output points from IDAS against central differences
// of whole runs, with a bound on the differences' own error so that a
// correct model is never reported wrong.
//
// For each parameter p_k and steps h = c * max(|p_k|, range width), c in
// {10, 1, 0.1} x relative_step, with D(h) = (E(p + h) - E(p - h)) / 2h:
//   R1 = (4 D(h/2) - D(h)) / 3,  R2 = (4 D(h/4) - D(h/2)) / 3   (Richardson)
// and R2's error is bounded by the sum of
//   truncation  |R2 - R1| / 5   (asymptotically / 15, R being O(h^4)),
//   noise       6 e / h, with e the integration error of E, estimated as
//               max |E(tol) - E(10 tol)| (an over-estimate, about 9x),
//   and the sensitivity's own integration error, max |S(tol) - S(10 tol)|.
// The step with the smallest bound is kept; a sensitivity passes when
// max |S - R2| over samples and outputs is within twice that bound.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include "mechsynth/common/errors.hpp"
#include "mechsynth/multibody/integrator/simulator.hpp"

namespace mechsynth::multibody {

struct DerivativeCheckOptions {
  /// IDAS rtol of every run of the check; 0: 1e-11. atol: rtol times the
  /// model's size.
  double rtol = 0.0;
  double relative_step = 1e-3;  ///< h_k = relative_step * max(|p_k|, range width of p_k)
  /// Whether rtol is finite and not negative and the step in (0, 0.5); why not in *why.
  bool isValid(std::string* why) const {
    if (!(std::isfinite(rtol) && rtol >= 0)) return common::invalid(why, "rtol must be finite and not negative (0: 1e-11)");
    if (!(relative_step > 0 && relative_step < 0.5)) return common::invalid(why, "the relative step must lie in (0, 0.5)");
    return true;
  }
};

struct DerivativeCheck {
  struct Parameter {
    std::string name;
    double step = 0.0;         ///< h [the parameter's unit]
    double max_derivative = 0.0;  ///< max |d point / d p| over samples and outputs
    double max_error = 0.0;    ///< max |sensitivity - differences|
    double bound = 0.0;        ///< what the differences' own error allows
    bool completed = false;    ///< every run of its differences completed
    bool passed() const { return completed && max_error <= bound; }
  };
  std::vector<Parameter> parameters;
  double rtol = 0.0, atol = 0.0;  ///< of the check's runs
  bool base_completed = false;    ///< the sensitivity runs completed
  double jacobian_norm = 0.0;     ///< max over parameters of max_derivative
  bool ok() const;                ///< every parameter checked and within its bound
  /// max over parameters of max_error / max(max_derivative, 1e-300)
  double worstRelativeError() const;
  std::string report() const;
};

/// Checks the engine's sensitivities at p (every parameter of the model).
DerivativeCheck checkDerivatives(const Model& model, std::span<const double> p, SimulatorOptions options = {},
                                 DerivativeCheckOptions check = {});

/// Checks given sensitivities (`given.dpoints`, for the parameters in
/// `given.sens`) against the differences; checkDerivatives with the engine's
/// own, and the tests with deliberately wrong ones.
DerivativeCheck checkSensitivities(const Model& model, std::span<const double> p, const SimulationResult& given,
                                   SimulatorOptions options = {}, DerivativeCheckOptions check = {});

}  // namespace mechsynth::multibody
