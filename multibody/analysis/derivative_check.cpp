#include "mechsynth/multibody/analysis/derivative_check.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

namespace mechsynth::multibody {

namespace {

double maxAbs(const Eigen::MatrixXd& m) { return m.size() ? m.cwiseAbs().maxCoeff() : 0.0; }

SimulatorOptions checkOptions(const Model& model, SimulatorOptions o, const DerivativeCheckOptions& c) {
  o.rtol = c.rtol > 0.0 ? c.rtol : 1e-11;
  o.atol = 0.0;  // rtol times the model's size
  o.sens_parameters.clear();
  return o.resolved(model);
}

}  // namespace

bool DerivativeCheck::ok() const {
  return base_completed && !parameters.empty() &&
         std::all_of(parameters.begin(), parameters.end(), [](const Parameter& q) { return q.passed(); });
}

double DerivativeCheck::worstRelativeError() const {
  double w = 0.0;
  for (const auto& q : parameters) w = std::max(w, q.max_error / std::max(q.max_derivative, 1e-300));
  return w;
}

std::string DerivativeCheck::report() const {
  std::ostringstream os;
  char line[256];
  std::snprintf(line, sizeof line, "derivative check (runs at rtol %.3g, atol %.3g): %s", rtol, atol,
                ok() ? "passed" : base_completed ? "FAILED" : "FAILED (the sensitivity run did not complete)");
  os << line;
  std::snprintf(line, sizeof line, "\n  %-16s %12s %12s %12s %12s  %s", "parameter", "step", "max |dE/dp|",
                "max error", "bound", "");
  os << line;
  for (const auto& q : parameters) {
    std::snprintf(line, sizeof line, "\n  %-16s %12.4g %12.4g %12.4g %12.4g  %s", q.name.c_str(), q.step,
                  q.max_derivative, q.max_error, q.bound,
                  !q.completed ? "runs failed" : q.passed() ? "ok" : "WRONG");
    os << line;
  }
  return os.str();
}

namespace {

// o with sensitivities in the given parameters, its tolerances times `loosen`.
SimulatorOptions sensitivityOptions(const Model& model, SimulatorOptions o, const std::vector<int>& sens, double loosen) {
  o.rtol *= loosen;
  o.atol *= loosen;
  o.sensitivities = true;
  o.sens_parameters.clear();
  for (int j : sens) o.sens_parameters.push_back(model.parameters()[static_cast<size_t>(j)].name);
  return o;
}

// `given` against the differences; `engine` is the engine's own sensitivity
// run at the check's tolerance (the same run as `given` when the engine's
// sensitivities are the ones checked).
DerivativeCheck compare(const Model& model, std::span<const double> p, const SimulationResult& given,
                        const SimulationResult* engine, const SimulatorOptions& options,
                        const DerivativeCheckOptions& check) {
  DerivativeCheck out;
  const SimulatorOptions o = checkOptions(model, options, check);
  out.rtol = o.rtol;
  out.atol = o.atol;
  out.base_completed = given.summary.ok();
  if (!out.base_completed) return out;

  SimulatorOptions plainOpt = o;
  plainOpt.sensitivities = false;
  Simulator plain(model, plainOpt);
  // The integration errors of E and of the sensitivities, from runs at 10 tol.
  const SimulatorOptions looseOpt = sensitivityOptions(model, o, given.sens, 10.0);
  // The engine's own sensitivities at tol, not the given ones: those may be wrong.
  SimulationResult ownRun;
  if (!engine) ownRun = Simulator(model, sensitivityOptions(model, o, given.sens, 1.0)).run(p);
  const SimulationResult& atTol = engine ? *engine : ownRun;
  const SimulationResult loose = Simulator(model, looseOpt).run(p);
  const bool errorsKnown = atTol.summary.ok() && loose.summary.ok() && loose.points.rows() == atTol.points.rows() &&
                           atTol.points.rows() == given.points.rows();
  const double eE = errorsKnown ? maxAbs(atTol.points - loose.points) : 0.0;

  std::vector<double> pp(p.begin(), p.end());
  auto differences = [&](size_t j, double h, Eigen::MatrixXd& D) {
    pp[j] = p[j] + h;
    const SimulationResult plus = plain.run(pp);
    pp[j] = p[j] - h;
    const SimulationResult minus = plain.run(pp);
    pp[j] = p[j];
    if (!plus.summary.ok() || !minus.summary.ok() || plus.points.rows() != given.points.rows() ||
        minus.points.rows() != given.points.rows())
      return false;
    D = (plus.points - minus.points) / (2.0 * h);
    return true;
  };
  for (size_t k = 0; k < given.sens.size(); ++k) {
    const auto j = static_cast<size_t>(given.sens[k]);
    const auto& par = model.parameters()[j];
    DerivativeCheck::Parameter q;
    q.name = par.name;
    const Eigen::MatrixXd& S = given.dpoints[k];
    q.max_derivative = maxAbs(S);
    const double sensError =
        errorsKnown && k < loose.dpoints.size() ? maxAbs(atTol.dpoints[k] - loose.dpoints[k]) : 0.0;
    const double scale = std::max({std::abs(p[j]), par.upper - par.lower, 1e-300});
    // Each step of the ladder: R2 from h/2 and h/4, its error bounded by its
    // distance from R1 (h and h/2) and by the noise; the smallest bound wins.
    q.bound = std::numeric_limits<double>::infinity();
    for (const double rung : {10.0, 1.0, 0.1}) {
      const double h = rung * check.relative_step * scale;
      Eigen::MatrixXd D1, D2, D3;
      if (!errorsKnown || !differences(j, h, D1) || !differences(j, h / 2, D2) || !differences(j, h / 4, D3)) continue;
      const Eigen::MatrixXd R1 = (4.0 * D2 - D1) / 3.0, R2 = (4.0 * D3 - D2) / 3.0;
      const double truncation = maxAbs(R2 - R1) / 5.0;  // asymptotically / 15: a margin of 3
      const double noise = 6.0 * eE / h;
      const double bound = 2.0 * (truncation + noise + sensError) + 1e-12 * q.max_derivative;
      if (bound < q.bound) {
        q.completed = true;
        q.step = h;
        q.bound = bound;
        q.max_error = maxAbs(S - R2);
      }
    }
    if (!q.completed) q.bound = 0.0;
    out.jacobian_norm = std::max(out.jacobian_norm, q.max_derivative);
    out.parameters.push_back(q);
  }
  return out;
}

}  // namespace

DerivativeCheck checkSensitivities(const Model& model, std::span<const double> p, const SimulationResult& given,
                                   SimulatorOptions options, DerivativeCheckOptions check) {
  return compare(model, p, given, nullptr, options, check);
}

DerivativeCheck checkDerivatives(const Model& model, std::span<const double> p, SimulatorOptions options,
                                 DerivativeCheckOptions check) {
  if (std::string why; !check.isValid(&why)) throw std::invalid_argument("derivative check options: " + why);
  SimulatorOptions o = checkOptions(model, options, check);
  o.sensitivities = true;
  const SimulationResult given = Simulator(model, o).run(p);
  return compare(model, p, given, &given, options, check);
}

}  // namespace mechsynth::multibody
