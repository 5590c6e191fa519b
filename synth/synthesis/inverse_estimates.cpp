#include "mechsynth/synth/synthesis/inverse_estimates.hpp"

#include <algorithm>
#include <random>
#include <span>
#include <stdexcept>

#include "mechsynth/surrogate/trainer.hpp"
#include "mechsynth/synth/synthesis/local_descent.hpp"
#include "mechsynth/synth/synthesis/model_identity.hpp"
#include "mechsynth/synth/synthesis/path_index.hpp"
#include "mechsynth/synth/synthesis/path_network.hpp"
#include "mechsynth/synth/synthesis/path_search.hpp"
#include "mechsynth/synth/synthesis/trajectory_index.hpp"

namespace mechsynth::synth {

namespace {

// The timing-free surrogate's starts (path_network.hpp): the network's shape
// for each frame of the points, placed where they are (alignPath, place),
// best first by how well the placed curve passes through the points in
// order; each with its instants. Empty if no estimate completes the cycle;
// `complete` counts those that do.
std::vector<std::vector<double>> networkPathStarts(const TrajectoryObjective& f, const PathEstimates& est, int& complete) {
  const DesignSpace& d = f.design();
  const size_t np = d.index.size();
  const std::span<const double> lower(d.lower.data(), np), upper(d.upper.data(), np);
  std::vector<std::pair<double, std::vector<double>>> ranked;
  Eigen::MatrixXd c;
  complete = 0;
  for (const std::vector<double>& x : est.designs) {
    if (!f.curve(x, c)) continue;
    ++complete;
    const PathAlignment a = alignPath(c, f.target().x, f.target().y, f.placement(x).freedomAt(x, lower, upper));
    if (auto placed = placedStart(f, x, c, a.placement)) ranked.emplace_back(a.match.cost, std::move(*placed));
  }
  std::stable_sort(ranked.begin(), ranked.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<std::vector<double>> starts;
  for (auto& r : ranked) starts.push_back(std::move(r.second));
  return starts;
}

}  // namespace

// The surrogate and hybrid methods on a path, from the estimates of a path
// network, the nearest designs of an index (o.candidates of them), or both.
// The surrogate: the best placed estimate. The hybrid: LM from each placed
// estimate, best placed first; then, while none converges, two rounds of the
// path search's screen over designs drawn around the estimates (a fifth of
// the network's output range, as wide as its validation error and more), 8
// descents from the best of 80 each.
std::vector<double> pathNetworkMethod(const TrajectoryObjective& f, Method method, const SolverOptions& o,
                                      const surrogate::SurrogateModel* net, const PathIndex* index, StageStop& stop,
                                      Minima& seen, SynthesisResult& r) {
  const DesignSpace& d = f.design();
  const size_t np = d.index.size();
  const std::span<const double> lower(d.lower.data(), np), upper(d.upper.data(), np);
  PathEstimates est;
  if (net) est = pathEstimates(*net, f.model(), d.index, lower, upper, f.target().x, f.target().y);
  if (index) {
    PathEstimates near = nearestPathDesigns(*index, f.model(), d.index, lower, upper, f.target().x, f.target().y,
                                            o.candidates);
    for (auto& v : near.designs) est.designs.push_back(std::move(v));
    if (est.spread.empty()) est.spread = near.spread;
  }
  const std::vector<std::vector<double>> starts = networkPathStarts(f, est, r.candidates_complete);
  r.candidates = static_cast<int>(est.designs.size());
  const std::string source = net && index ? "the network's and the index's" : net ? "the network's" : "the index's";
  stop = {SynthesisStop::NetworkEstimate, starts.empty() ? source + " estimates (none completes the cycle)"
                                                         : source + " best placed estimate"};
  if (method == Method::Surrogate) return starts.empty() ? f.withInstants(est.designs.front()) : starts.front();
  const SolverOptions each = pathDescent(o);
  BestDesign best;
  for (size_t k = 0; k < starts.size(); ++k) {
    std::vector<double> x = starts[k];
    StageStop how;
    descend(f, "LM", x, each, how);
    const double v = f(x, {});
    best.offer(x, v);
    seen.add(x, v, how.stationary, false);
    stop = {how.reason, "LM from " + source + " placed estimate " + std::to_string(k + 1) + " of " +
                            std::to_string(starts.size()) + ", " + how.text, how.stationary};
    if (enoughExact(o, seen)) return best.x;
  }
  long n = 0;
  const DrawDesign around = [&](std::mt19937_64& rng, std::vector<double>& x) {
    const std::vector<double>& e = est.designs[static_cast<size_t>(n++) % est.designs.size()];
    std::normal_distribution<double> g(0.0, 0.2);
    for (size_t i = 0; i < np; ++i) x[i] = std::clamp(e[i] + est.spread[i] * g(rng), d.lower[i], d.upper[i]);
  };
  for (int k = 0; k < 2; ++k) {
    const SearchRound round{"around " + source + " estimates, round " + std::to_string(k + 1),
                            o.seed + static_cast<unsigned long>(k) * 7919, 80, 8, false};
    if (screenAndDescend(f, o, around, round, best, stop, seen)) break;
  }
  if (best.x.empty()) best.x = starts.empty() ? f.withInstants(est.designs.front()) : starts.front();
  return best.x;
}

void requireInverseFor(const TrajectoryObjective& f, Method method, const surrogate::SurrogateModel* net,
                       const PathIndex* index, const TrajectoryIndex* nearest) {
  if (index) {
    requireIndexFor(*index, f.model());
    if (!f.timing()) throw std::invalid_argument("a path index serves paths without timing; the target is timed");
  }
  if (nearest && f.timing()) throw std::invalid_argument("a trajectory index serves timed targets; this one is a path");
  const bool networked = method == Method::Surrogate || method == Method::Hybrid;
  if (!networked || (!net && (index || nearest))) return;  // an index alone serves its kind of target
  if (!net)
    throw std::invalid_argument("the " + methodName(method) + " method needs a trained network (--network) or a path " +
                                "index; the global and local methods need neither");
  requireNetworkFor(*net, f.model());
  if (f.timing() && !net->path)
    throw std::invalid_argument("the " + methodName(method) + " method on a path without timing needs a path network "
                                "(`mechsynth train-paths`); this one reads timed trajectories");
  if (!f.timing() && net->path)
    throw std::invalid_argument("this network reads paths without timing; the target is timed (drop its t column, "
                                "or use a trajectory network)");
}

std::vector<std::vector<double>> trajectoryCandidates(const TrajectoryObjective& f, const SolverOptions& o,
                                                      const surrogate::SurrogateModel* net,
                                                      const TrajectoryIndex* nearest, SynthesisResult& r) {
  const DesignSpace& d = f.design();
  const std::string what = nearest ? "the trajectory index" : "the network";
  const int64_t steps = nearest ? nearest->samples() : net->arch.steps;
  const std::vector<std::string>& names = nearest ? nearest->names() : net->names;
  if (!f.target().dense || static_cast<int64_t>(f.target().t.size()) != steps)
    throw std::invalid_argument(what + " needs the dense trajectory: " + std::to_string(steps) +
                                " points at the model's sample instants");
  if (names.size() != d.index.size())
    throw std::invalid_argument(what + " holds other parameters than the design variables");
  for (size_t k = 0; k < d.index.size(); ++k)
    if (names[k] != f.model().parameters()[static_cast<size_t>(d.index[k])].name)
      throw std::invalid_argument(what + " holds '" + names[k] + "' where the design has '" +
                                  f.model().parameters()[static_cast<size_t>(d.index[k])].name + "'");
  std::vector<float> traj;
  for (size_t k = 0; k < f.target().t.size(); ++k)
    traj.push_back(static_cast<float>(f.target().x[k])), traj.push_back(static_cast<float>(f.target().y[k]));
  std::vector<std::vector<double>> candidates =
      nearest ? nearest->nearest(traj.data(), o.candidates) : surrogate::predictCandidates(*net, traj.data());
  if (candidates.size() < 2) return candidates;
  // several candidates (a mixture's, a CVAE's, the nearest sets'), best simulated fit first (one simulation each)
  std::vector<std::pair<double, size_t>> fit;
  for (size_t k = 0; k < candidates.size(); ++k) {
    const Evaluation e = f.evaluate(candidates[k]);
    fit.emplace_back(e.objective, k);
    r.candidates_complete += e.complete;
  }
  std::stable_sort(fit.begin(), fit.end());
  std::vector<std::vector<double>> ranked;
  for (const auto& [v, k] : fit) ranked.push_back(candidates[k]);
  r.candidates = static_cast<int>(ranked.size());
  return ranked;
}

}  // namespace mechsynth::synth
