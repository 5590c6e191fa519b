#include "mechsynth/synth/synthesis/local_descent.hpp"

#include <algorithm>
#include <cmath>

#include "mechsynth/synth/synthesis/levenberg_marquardt.hpp"
#include "mechsynth/synth/synthesis/nlopt_descent.hpp"

namespace mechsynth::synth {

namespace {

// LM on the objective's residuals (a path's in its instants too, along its curved valleys).
std::optional<double> levenbergMarquardt(const TrajectoryObjective& f, std::vector<double>& x, int evals,
                                         double stopRmse, StageStop& termination, Accuracy a) {
  const BoxLeastSquares pr{f.design().lower, f.design().upper,
                           [&f, a](const std::vector<double>& y, Eigen::VectorXd& r, Eigen::MatrixXd* J) {
                             return f.residuals(y, r, J, a);
                           },
                           f.timing() != nullptr};
  return levenbergMarquardt(pr, x, evals, stopRmse, termination);
}

}  // namespace

void runLocal(const TrajectoryObjective& f, const std::string& name, std::vector<double>& x, int evals,
              double stopRmse, StageStop& termination, Accuracy a) {
  if (name == "LM") {
    if (const auto cost = levenbergMarquardt(f, x, evals, stopRmse, termination, a)) {
      // stuck (a valley of singular designs, the box): SLSQP from where LM
      // stopped; not for a path, whose LM stops in a long valley that SLSQP
      // does not shorten either
      if (std::sqrt(*cost) > 10 * stopRmse && !f.timing() && !termination.stationary) {
        runNlopt(f, "LD_SLSQP", x, evals, stopRmse, termination, a);
        termination.text = "LM stalled, then LD_SLSQP: " + termination.text;
      }
      return;
    }
    // a singular start has no residual Jacobian: let SLSQP find its way out of the penalty first
    runNlopt(f, "LD_SLSQP", x, evals, stopRmse, termination, a);
    StageStop more;
    if (levenbergMarquardt(f, x, evals, stopRmse, more, a)) termination = {more.reason, termination.text + ", then LM: " + more.text};
    return;
  }
  runNlopt(f, name, x, evals, stopRmse, termination, a);
}

// runLocal, the way down at the coarse tolerance (to o.coarse_rmse), the
// end at the scoring one.
void descend(const TrajectoryObjective& f, const std::string& name, std::vector<double>& x, const SolverOptions& o,
             StageStop& termination) {
  const long calls0 = f.calls();
  if (o.coarse_rmse > o.stop_rmse) {
    runLocal(f, name, x, o.max_evals, o.coarse_rmse, termination, Accuracy::Coarse);
  }
  const int left = std::max(10, o.max_evals - static_cast<int>(f.calls() - calls0));
  runLocal(f, name, x, left, o.stop_rmse, termination);
}

// A path's descent options: four times the budget, as a path's valleys are
// long and each geodesic step costs two evaluations.
SolverOptions pathDescent(const SolverOptions& o) {
  SolverOptions each = o;
  each.max_evals = 4 * o.max_evals;
  return each;
}

// A timed target's residuals against white noise: their mean square over
// half the mean square of successive differences, about 1 for independent
// noise (the ratio's spread over 500 points: about 0.05) and 1 + m^2 / (2
// sigma^2) for a smooth misfit m under noise sigma, so a ratio up to
// kNoiseRatio leaves a misfit below 0.8 sigma. Nothing for targets too sparse
// to tell (a smooth misfit at a few points looks like noise).
std::optional<double> noiseRatio(const TrajectoryObjective& f, const std::vector<double>& x) {
  const auto K = static_cast<Eigen::Index>(f.target().size());
  if (K < 50) return std::nullopt;
  Eigen::VectorXd r;
  if (!f.residuals(x, r, nullptr) || r.size() < 2 * K) return std::nullopt;
  double sq = 0, diff = 0;
  for (Eigen::Index k = 0; k < K; ++k) {
    sq += r.segment<2>(2 * k).squaredNorm();
    if (k > 0) diff += (r.segment<2>(2 * k) - r.segment<2>(2 * k - 2)).squaredNorm();
  }
  sq /= static_cast<double>(K), diff /= static_cast<double>(K - 1);
  return diff > 0 ? std::optional<double>(sq / (0.5 * diff)) : std::nullopt;
}

}  // namespace mechsynth::synth
