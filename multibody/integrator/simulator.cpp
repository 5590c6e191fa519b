// The simulator: the IDAS integration (its session, tolerances, linear and
// nonlinear solvers and the callbacks into the equations) composed with the
// output sampler and the singularity monitor; its options and summary, and
// the Simulator's own functions (simulator_impl.hpp says where the rest is).
#include "mechsynth/multibody/integrator/simulator.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include <idas/idas.h>
#include <sundials/sundials_version.h>

#include "mechsynth/multibody/integrator/simulator_impl.hpp"

namespace mechsynth::multibody {

// IDAGetReturnFlagName returns a malloc'd string that the caller frees.
std::string idasFlagName(int flag) {
  char* name = IDAGetReturnFlagName(flag);
  std::string out = name ? name : "unknown";
  free(name);
  return out;
}

bool SimulatorOptions::isValid(std::string* why) const {
  auto fail = [why](const char* msg) { return common::invalid(why, msg); };
  if (!(rtol >= 0.0) || !(atol >= 0.0) || !(atol_multipliers > 0.0))
    return fail("tolerances must be positive (or 0 for the default)");
  if (!(initial_step >= 0.0)) return fail("initial_step must be positive, or 0 (automatic)");
  if (!(step_growth_threshold >= 1.0 && max_step_growth >= step_growth_threshold))
    return fail("step growth: need 1 <= step_growth_threshold <= max_step_growth");
  if (!(min_step_fraction > 0.0 && min_step_fraction < 1e-3)) return fail("min_step_fraction must be in (0, 1e-3)");
  if (max_steps < 1) return fail("max_steps must be at least 1");
  if (!(singular_threshold >= 0.0)) return fail("singular_threshold must be non-negative");
  if (!(fold_trigger >= 0.0 && fold_trigger <= 1.0)) return fail("fold_trigger must be in [0, 1]");
  for (size_t k = 1; k < times.size(); ++k)
    if (!(times[k] > times[k - 1])) return fail("output times must increase strictly");
  return true;
}

std::string SimulationSummary::briefReport() const {
  std::ostringstream os;
  os << (analysis == Analysis::Kinematic ? "kinematic" : "dynamic") << " analysis: ";
  switch (termination()) {
    case Termination::Success: os << "completed"; break;
    case Termination::Singular: os << "SINGULAR"; break;
    case Termination::Failure: os << "FAILED"; break;
  }
  os << " at t = " << t_end << " s";
  if (!driver_positions.empty()) {
    os << " (";
    for (size_t d = 0; d < driver_positions.size(); ++d) {
      const bool slide = d < driver_slides.size() && driver_slides[d];
      os << (d ? ", " : "") << (slide ? "driver slide " : "driver angle ")
         << (slide ? driver_positions[d] : driver_positions[d] * 180.0 / M_PI) << (slide ? "" : " deg");
    }
    os << ")";
  }
  if (!cause.empty()) os << ": " << cause;
  os << "; singularity measure " << singularity_measure << " (1 at the start); " << ida_flag << ", " << steps << " steps, " << residual_evals << " residuals, " << jacobian_evals
     << " Jacobians, " << newton_iterations << " Newton iterations, " << newton_failures << " Newton failures, "
     << error_test_failures << " error-test failures, order " << last_order;
  if (sens_newton_iterations) os << ", " << sens_newton_iterations << " sensitivity Newton iterations";
  if (!passages.empty()) os << ", " << passages.size() << " singular configurations passed in the damped form";
  os << ", " << wall_s * 1e6 << " us";
  return os.str();
}

namespace {
// The options' sensitivity parameters by index (all, if none is named).
std::vector<int> sensitivityParameters(const Model& m, const SimulatorOptions& opt) {
  std::string why;
  if (!opt.isValid(&why)) throw std::invalid_argument("simulator options: " + why);
  std::vector<int> sens;
  if (!opt.sensitivities) return sens;
  if (opt.sens_parameters.empty()) {
    for (int k = 0; k < m.np(); ++k) sens.push_back(k);
  } else {
    for (const auto& name : opt.sens_parameters) {
      auto k = m.findParameter(name);
      if (!k) throw std::invalid_argument("sensitivity parameter '" + name + "' is not a parameter of the model");
      sens.push_back(k->value);
    }
  }
  if (sens.empty()) throw std::invalid_argument("sensitivities requested but the model has no parameter");
  return sens;
}

// The options' output instants, or the model's span sampled evenly.
std::vector<double> instantsOf(const Model& m, const SimulatorOptions& opt) {
  std::vector<double> times = opt.times;
  if (times.empty()) {
    const auto& sp = m.span();
    for (int k = 0; k < sp.samples; ++k) times.push_back(sp.t0 + (sp.t1 - sp.t0) * k / (sp.samples - 1));
  }
  return times;
}
}  // namespace

Simulator::Impl::Impl(const Model& m, const SimulatorOptions& o)
    : model(m),
      opt(o.resolved(m)),
      eq(m, opt.eliminate_prescribed),
      sens(sensitivityParameters(m, opt)),
      times(instantsOf(m, opt)),
      sparse(opt.linear_solver == LinearSolverKind::Sparse ||
             (opt.linear_solver == LinearSolverKind::Auto && eq.size() > 60)),
      data(eq.nq(), eq.nc()),
      monitor(eq, data, opt, sparse),
      sampler(m, eq, data, opt, sens, times) {
  if (times.size() < 2) throw std::invalid_argument("simulator options: need at least two output times");
  checkRecordingBudget();
  create();  // what it made before a failure is freed with the session
}


void Simulator::Impl::checkRecordingBudget() const {
  const double nq = model.nq(), outputs = 2.0 * static_cast<double>(model.outputs().size());
  const bool bodies = opt.record_bodies || eq.analysis() == Analysis::Dynamic;
  double perInstant = 1.0 + outputs + (bodies ? 2.0 * nq : 0.0) + (eq.analysis() == Analysis::Dynamic ? model.nc() : 0.0);
  perInstant += static_cast<double>(sens.size()) * (outputs + (opt.body_sensitivities ? nq : 0.0));
  const double bytes = 8.0 * perInstant * static_cast<double>(times.size());
  if (bytes > kRecordingBudget) {
    std::ostringstream msg;
    msg.precision(3);
    msg << "a run at " << times.size() << " instants would record " << bytes / (1 << 20) << " MiB ("
        << perInstant << " values per instant: time, outputs" << (bodies ? ", body coordinates and rates" : "")
        << (sens.empty() ? "" : ", sensitivities") << "), more than the " << kRecordingBudget / (1 << 20)
        << " MiB a run may hold; use fewer samples, outputs or sensitivity parameters";
    throw std::invalid_argument(msg.str());
  }
}

double Simulator::Impl::firstStep(const Eigen::VectorXd& y_0, const Eigen::VectorXd& ypp_0) const {
  if (opt.initial_step > 0.0) return opt.initial_step;
  if (ypp_0.size() == 0) return 1e-5;
  double sum = 0.0;
  for (Eigen::Index i = 0; i < y_0.size(); ++i) {
    const double w = ypp_0(i) / (opt.rtol * std::abs(y_0(i)) + atol_y(i));
    sum += w * w;
  }
  const double norm = std::sqrt(sum / static_cast<double>(y_0.size()));
  const double span = times.back() - times.front();
  // Half the step at which the first-order error equals the tolerance:
  // fewest steps on the reference four-bar from 1e-5 to 3e-9 (0.1 to 1 tried).
  const double h = norm > 0.0 ? 0.5 * std::sqrt(2.0 / norm) : 0.01 * span;
  return std::clamp(h, 1e-6 * min_step, 0.01 * span);
}

const char* stopReasonName(StopReason r) {
  switch (r) {
    case StopReason::None: return "none";
    case StopReason::NonFiniteParameter: return "non-finite parameter";
    case StopReason::DegenerateGeometry: return "degenerate geometry";
    case StopReason::SingularAtStart: return "singular at the start";
    case StopReason::SingularConfiguration: return "dead centre or lost assembly";
    case StopReason::IntegratorFailure: return "integrator failure";
    case StopReason::StoppedEarly: return "stopped early";
  }
  return "?";
}

std::string sundialsVersion() {
  char v[64] = {0};
  SUNDIALSGetVersion(v, sizeof v);
  return v;
}

Simulator::Simulator(const Model& model, SimulatorOptions options)
    : impl_(std::make_unique<Impl>(model, std::move(options))) {}
Simulator::~Simulator() = default;
SimulationResult Simulator::run(std::span<const double> p) {
  SimulationResult r;
  impl_->run(p, r);
  return r;
}
void Simulator::run(std::span<const double> p, SimulationResult& out) { impl_->run(p, out); }

const std::vector<double>& Simulator::outputTimes() const { return impl_->times; }

void Simulator::setOutputTimes(const std::vector<double>& times) {
  auto& now = impl_->times;
  if (times.size() < 2 || times.front() != now.front() || times.back() != now.back())
    throw std::invalid_argument("output times: the first and the last must stay those the simulator was made with");
  for (size_t k = 1; k < times.size(); ++k)
    if (!(times[k] > times[k - 1])) throw std::invalid_argument("output times must increase strictly");
  now = times;  // the sampler reads them by reference, every run
  impl_->checkRecordingBudget();
}
const Model& Simulator::model() const { return impl_->model; }
const SimulatorOptions& Simulator::options() const { return impl_->opt; }

}  // namespace mechsynth::multibody
