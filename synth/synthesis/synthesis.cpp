#include "mechsynth/synth/synthesis/synthesis.hpp"

#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "mechsynth/synth/synthesis/global_search.hpp"
#include "mechsynth/synth/synthesis/inverse_estimates.hpp"
#include "mechsynth/synth/synthesis/local_descent.hpp"
#include "mechsynth/synth/synthesis/minima.hpp"
#include "mechsynth/synth/synthesis/nlopt_descent.hpp"

namespace mechsynth::synth {

Method parseMethod(const std::string& n) {
  if (n == "surrogate") return Method::Surrogate;
  if (n == "local") return Method::Local;
  if (n == "derivative-free") return Method::DerivativeFree;
  if (n == "global") return Method::Global;
  if (n == "hybrid") return Method::Hybrid;
  throw std::invalid_argument("unknown method '" + n + "' (surrogate, local, derivative-free, global, hybrid)");
}

std::string methodName(Method m) {
  switch (m) {
    case Method::Surrogate: return "surrogate";
    case Method::Local: return "local";
    case Method::DerivativeFree: return "derivative-free";
    case Method::Global: return "global";
    case Method::Hybrid: return "hybrid";
  }
  return "?";
}

std::string SynthesisResult::briefReport() const {
  std::ostringstream os;
  os << method << " (" << algorithm << "): RMSE " << rmse << ' ' << length_unit << " over ";
  if (singular)
    os << "the " << reached << " of " << points << " target points it reaches: the design is singular ("
       << singular_cause << ")";
  else
    os << points << " target points";
  os << ", " << simulator_calls << " simulator calls, " << wall_s * 1e3 << " ms; " << termination;
  return os.str();
}

namespace {

using Clock = std::chrono::steady_clock;

// The local and hybrid methods from x. The hybrid starts close: LM without
// a coarse descent (it only adds calls), then a mixture's next candidates
// while the best so far is neither exact nor at the noise (judged again
// only when the best changes: a simulation each time).
void refine(const TrajectoryObjective& f, Method method, const SolverOptions& o,
            const std::vector<std::vector<double>>& candidates, bool fromIndex, std::vector<double>& x,
            StageStop& stop, SynthesisResult& r) {
  const std::string alg = !o.algorithm.empty() ? o.algorithm : method == Method::Hybrid ? "LM" : "LD_SLSQP";
  r.algorithm = (method == Method::Hybrid ? (fromIndex ? "trajectory index + " : "network + ") : "") + alg;
  if (method != Method::Hybrid) return descend(f, alg, x, o, stop);
  runLocal(f, alg, x, o.max_evals, o.stop_rmse, stop);
  auto atNoise = [&] {
    const auto ratio = stop.stationary ? noiseRatio(f, x) : std::nullopt;
    return ratio && *ratio <= kNoiseRatio;
  };
  double best = f(x, {});
  bool noise = candidates.size() > 1 && !o.atTarget(best) && atNoise();
  for (size_t k = 1; k < candidates.size() && !o.atTarget(best) && !noise; ++k) {
    std::vector<double> y = candidates[k];
    StageStop how;
    runLocal(f, alg, y, o.max_evals, o.stop_rmse, how);
    if (const double v = f(y, {}); v < best) {
      best = v, x = y;
      stop = {how.reason, std::string(fromIndex ? "LM from the nearest set " : "LM from the network's candidate ") +
                              std::to_string(k + 1) + ", " + how.text, how.stationary};
      noise = atNoise();
    }
  }
}

// The methods on a timed target (and the local, derivative-free and global
// ones on a path) from x: the inverse's estimate first where there is one.
std::vector<double> solveFromStart(const TrajectoryObjective& f, Method method, const SolverOptions& o,
                                   const surrogate::SurrogateModel* net, const TrajectoryIndex* nearest,
                                   std::vector<double> x, StageStop& stop, Minima& seen, SynthesisResult& r) {
  std::vector<std::vector<double>> candidates;  // the inverse's, best simulated fit first
  if (method == Method::Surrogate || method == Method::Hybrid) {
    candidates = trajectoryCandidates(f, o, net, nearest, r);
    x = candidates.front();
    stop = {SynthesisStop::NetworkEstimate, nearest ? "the nearest set of best fit"
                                            : candidates.size() > 1 ? "the network's best candidate" : "network estimate"};
    r.algorithm = nearest ? "trajectory index" : "network";
  }
  x = f.withInstants(x);  // a path: the start's instants where it passes nearest the points
  switch (method) {
    case Method::Surrogate: break;
    case Method::Hybrid:
    case Method::Local: refine(f, method, o, candidates, nearest != nullptr, x, stop, r); break;
    case Method::DerivativeFree:
      r.algorithm = o.algorithm.empty() ? "LN_BOBYQA" : o.algorithm;
      runNlopt(f, r.algorithm, x, 4 * o.max_evals, o.stop_rmse, stop);
      break;
    case Method::Global: {
      const std::string g = o.algorithm.empty() ? "GN_CRS2_LM" : o.algorithm;
      r.algorithm = f.timing() ? "screened multistart + LM" : g + " + LM";
      x = globalSearch(f, g, o, stop, seen);
      break;
    }
  }
  return x;
}

// The hybrid where it did not converge: an inexact timed target's minimum
// that explains all but the noise is the optimum; otherwise the network's
// estimate lay in another basin (the inverse is not unique): search globally.
void hybridFallback(const TrajectoryObjective& f, const SolverOptions& o, std::vector<double>& x, Evaluation& e,
                    StageStop& stop, Minima& seen) {
  if (!f.timing() && !o.atTarget(e.objective) && stop.stationary)
    if (const auto ratio = noiseRatio(f, x); ratio && *ratio <= kNoiseRatio)
      stop = {SynthesisStop::NoiseLevel, stop.text + "; its residuals are noise (mean square " + shortNumber(*ratio) +
                                             " x half that of their successive differences)", true};
  if (o.atTarget(e.objective) || stop.reason == SynthesisStop::NoiseLevel || stop.reason == SynthesisStop::Agreed)
    return;
  StageStop how;
  const std::vector<double> g = globalSearch(f, "GN_CRS2_LM", o, how, seen);
  if (Evaluation eg = f.evaluate(g); eg.objective < e.objective) x = g, e = std::move(eg);
  stop = {how.reason, stop.text + "; not converged, then global: " + how.text};
}

// The result from the final design's evaluation; the distinct designs
// beside it when more than one is asked for.
void summarise(const TrajectoryObjective& f, const SolverOptions& o, const std::vector<double>& x,
               const Evaluation& e, const StageStop& stop, Minima& seen, SynthesisResult& r) {
  const DesignSpace& d = f.design();
  r.design = x;
  r.parameters = d.full(x);
  r.objective = e.objective;
  r.sse = e.sse;
  if (f.timing()) r.instants = e.instants, r.order_excess = e.order_excess;
  r.termination = stop.text;
  r.stop = stop.reason;
  r.singular = !e.complete;
  r.score = std::sqrt(r.objective);
  r.rmse = r.score;
  r.points = static_cast<long>(f.target().size());
  r.reached = r.points;
  r.length_unit = f.model().lengthUnit();
  if (r.singular) {
    // What the user reads is the error where the design runs, and where it stops, not the penalty score.
    r.reached = e.reached;
    r.rmse = e.rmse();
    std::ostringstream why;
    why << e.summary.cause;
    if (e.summary.cause.find("t = ") == std::string::npos) why << " at t = " << e.summary.t_end << " s";
    r.singular_cause = why.str();
    r.stop = SynthesisStop::Singular;
  }
  if (o.solutions <= 1) {
    r.solutions.push_back({r.design, r.parameters, r.rmse, r.instants, 1, r.singular});
    return;
  }
  seen.add(x, r.objective, stop.stationary);
  for (const Minima::Entry& m : seen.best(static_cast<size_t>(o.solutions))) {
    const Evaluation at = m.x == x ? e : f.evaluate(m.x);
    r.solutions.push_back({m.x, d.full(m.x), at.rmse(), f.timing() ? at.instants : std::vector<double>{},
                           m.descents, !at.complete});
  }
}

}  // namespace

SynthesisResult synthesise(const TrajectoryObjective& f, Method method, const SolverOptions& o,
                           const surrogate::SurrogateModel* net, const PathIndex* index, const TrajectoryIndex* nearest) {
  const auto t0 = Clock::now();
  const long calls0 = f.calls();
  if (std::string why; !o.isValid(&why)) throw std::invalid_argument("solver options: " + why);
  SynthesisResult r;
  r.method = methodName(method);
  const DesignSpace& d = f.design();
  const std::vector<double> start = o.start ? *o.start : d.centre();
  if (start.size() != d.index.size()) throw std::invalid_argument("the start has the wrong number of design variables");
  requireInverseFor(f, method, net, index, nearest);
  StageStop stop;
  // the parameters' part of the design tells minima apart (a path's instants follow from it)
  Minima seen(d.lower, d.upper, d.index.size());
  std::vector<double> x;
  if ((method == Method::Surrogate || method == Method::Hybrid) && f.timing()) {
    const std::string source = net && index ? "path network + index" : net ? "path network" : "path index";
    r.algorithm = method == Method::Hybrid ? source + " + LM" : source;
    x = pathNetworkMethod(f, method, o, net, index, stop, seen, r);
  } else {
    x = solveFromStart(f, method, o, net, nearest, start, stop, seen, r);
  }
  Evaluation e = f.evaluate(x);
  if (method == Method::Hybrid) hybridFallback(f, o, x, e, stop, seen);
  summarise(f, o, x, e, stop, seen, r);
  r.simulator_calls = f.calls() - calls0;
  r.wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
  return r;
}

}  // namespace mechsynth::synth
