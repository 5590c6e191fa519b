#include "multibody/derivative_check.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace mechsynth::multibody {

std::string DerivativeCheck::report() const {
  std::ostringstream os;
  os << "derivative check: " << (ok ? "" : "INCOMPLETE, ") << "max |sensitivity - central difference| = " << max_abs
     << " (" << relative() << " of the largest derivative " << jacobian_norm << ")";
  for (size_t k = 0; k < parameters.size(); ++k) os << "\n  " << parameters[k] << ": " << max_abs_error[k];
  return os.str();
}

DerivativeCheck checkDerivatives(const Model& model, std::span<const double> p, SimulatorOptions options,
                                 double relative_step) {
  DerivativeCheck out;
  options.sensitivities = true;
  Simulator withSens(model, options);
  const SimulationResult base = withSens.run(p);
  options.sensitivities = false;
  Simulator plain(model, options);
  out.ok = base.summary.ok();
  std::vector<double> pp(p.begin(), p.end());
  for (size_t k = 0; k < base.sens.size(); ++k) {
    const auto j = static_cast<size_t>(base.sens[k]);
    out.parameters.push_back(model.parameters()[j].name);
    const auto& par = model.parameters()[j];
    const double h = relative_step * std::max({1.0, std::abs(p[j]), par.upper - par.lower});
    pp[j] = p[j] + h;
    const SimulationResult plus = plain.run(pp);
    pp[j] = p[j] - h;
    const SimulationResult minus = plain.run(pp);
    pp[j] = p[j];
    double err = 0.0;
    if (plus.summary.ok() && minus.summary.ok() && base.summary.ok()) {
      const Eigen::MatrixXd fd = (plus.points - minus.points) / (2.0 * h);
      err = (fd - base.dpoints[k]).cwiseAbs().maxCoeff();
      out.jacobian_norm = std::max(out.jacobian_norm, base.dpoints[k].cwiseAbs().maxCoeff());
    } else {
      out.ok = false;
    }
    out.max_abs_error.push_back(err);
    out.max_abs = std::max(out.max_abs, err);
  }
  return out;
}

}  // namespace mechsynth::multibody
