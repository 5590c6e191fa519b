#include "mechsynth/synth/synthesis/nlopt_descent.hpp"

#include <nlopt.hpp>

#include <algorithm>
#include <stdexcept>
#include <utility>

namespace mechsynth::synth {

namespace {

nlopt::algorithm algorithmByName(const std::string& name) {
  static const std::vector<std::pair<std::string, nlopt::algorithm>> known{
      {"LD_SLSQP", nlopt::LD_SLSQP},     {"LD_LBFGS", nlopt::LD_LBFGS},       {"LD_MMA", nlopt::LD_MMA},
      {"LN_BOBYQA", nlopt::LN_BOBYQA},   {"LN_SBPLX", nlopt::LN_SBPLX},       {"GN_CRS2_LM", nlopt::GN_CRS2_LM},
      {"GN_ISRES", nlopt::GN_ISRES},     {"G_MLSL_LDS", nlopt::G_MLSL_LDS}};
  for (const auto& [n, a] : known)
    if (n == name) return a;
  std::string list = "LM (local methods)";
  for (const auto& k : known) list += ", " + k.first;
  throw std::invalid_argument("unknown NLopt algorithm '" + name + "' (" + list + ")");
}

StageStop resultOf(nlopt::result r) {
  switch (r) {
    case nlopt::SUCCESS: return {SynthesisStop::Converged, "success"};
    case nlopt::STOPVAL_REACHED: return {SynthesisStop::TargetReached, "target RMSE reached"};
    case nlopt::FTOL_REACHED: return {SynthesisStop::Converged, "objective tolerance reached"};
    case nlopt::XTOL_REACHED: return {SynthesisStop::Converged, "design tolerance reached"};
    case nlopt::MAXEVAL_REACHED: return {SynthesisStop::BudgetUsed, "evaluation budget used"};
    case nlopt::MAXTIME_REACHED: return {SynthesisStop::BudgetUsed, "time budget used"};
    case nlopt::ROUNDOFF_LIMITED: return {SynthesisStop::Converged, "round-off limited"};
    default: return {SynthesisStop::Failed, "failure"};
  }
}

}  // namespace

// One NLopt run on the unit box z in [0, 1]^d (x = lower + z (upper - lower)).
void runNlopt(const TrajectoryObjective& f, const std::string& algorithm, std::vector<double>& x, int evals,
              double stopRmse, StageStop& termination, Accuracy accuracy, const std::string& localName) {
  const nlopt::algorithm alg = algorithmByName(algorithm);
  const DesignSpace& d = f.design();
  const size_t n = d.size();
  std::vector<double> w(n), z(n);
  for (size_t k = 0; k < n; ++k) {
    w[k] = d.upper[k] - d.lower[k];
    z[k] = std::clamp((x[k] - d.lower[k]) / w[k], 0.0, 1.0);
  }
  nlopt::opt opt(alg, static_cast<unsigned>(n));
  opt.set_lower_bounds(std::vector<double>(n, 0.0));
  opt.set_upper_bounds(std::vector<double>(n, 1.0));
  struct Ctx {
    const TrajectoryObjective* f;
    const DesignSpace* d;
    const std::vector<double>* w;
    Accuracy accuracy;
  } ctx{&f, &d, &w, accuracy};
  opt.set_min_objective(
      [](unsigned m, const double* zz, double* g, void* data) -> double {
        auto& c = *static_cast<Ctx*>(data);
        std::vector<double> xx(m), gx(g ? m : 0);
        for (unsigned k = 0; k < m; ++k) xx[k] = c.d->lower[k] + zz[k] * (*c.w)[k];
        const double v = (*c.f)(xx, gx, c.accuracy);
        if (g)
          for (unsigned k = 0; k < m; ++k) g[k] = gx[k] * (*c.w)[k];
        return v;
      },
      &ctx);
  opt.set_stopval(stopRmse * stopRmse);
  opt.set_maxeval(evals);
  opt.set_xtol_rel(1e-12);
  opt.set_ftol_rel(1e-15);
  if (alg == nlopt::G_MLSL_LDS) {
    nlopt::opt local(algorithmByName(localName.empty() ? "LD_SLSQP" : localName), static_cast<unsigned>(n));
    local.set_xtol_rel(1e-10);
    local.set_ftol_rel(1e-14);
    local.set_stopval(stopRmse * stopRmse);
    local.set_maxeval(100);
    opt.set_local_optimizer(local);
  }
  if (alg == nlopt::GN_CRS2_LM) opt.set_population(static_cast<unsigned>(10 * (n + 1)));
  double v = 0;
  try {
    termination = resultOf(opt.optimize(z, v));
  } catch (const nlopt::roundoff_limited&) {
    termination = {SynthesisStop::Converged, "round-off limited"};
  } catch (const nlopt::forced_stop&) {
    termination = {SynthesisStop::Failed, "stopped"};
  } catch (const std::runtime_error& e) {
    // NLopt's SLSQP reports its own inner iteration limit as "bug: more than
    // iter SQP iterations"; it is a stop, not a defect.
    const std::string what = e.what();
    termination = what.find("more than iter SQP iterations") != std::string::npos
                      ? StageStop{SynthesisStop::BudgetUsed, "SLSQP's inner iteration limit reached"}
                      : StageStop{SynthesisStop::Failed, "NLopt stopped with a failure (" + what + ")"};
  }
  for (size_t k = 0; k < n; ++k) x[k] = d.lower[k] + z[k] * w[k];
}

void seedNlopt(uint64_t seed) { nlopt::srand(static_cast<unsigned long>(seed)); }

}  // namespace mechsynth::synth
