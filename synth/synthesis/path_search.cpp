#include "mechsynth/synth/synthesis/path_search.hpp"

#include <algorithm>
#include <span>

#include "mechsynth/synth/synthesis/local_descent.hpp"
#include "mechsynth/synth/synthesis/placement.hpp"

namespace mechsynth::synth {

namespace {

struct Candidate {
  double cost;
  std::vector<double> x;
  Eigen::MatrixXd curve;
  Similarity placement;
};

// The screen ranks shapes: 16 of a dense path's points, evenly by order, tell them apart.
std::pair<std::vector<double>, std::vector<double>> screenPoints(const TargetPoints& t) {
  std::vector<double> sx, sy;
  const size_t K = t.size(), kept = std::min<size_t>(K, 16);
  for (size_t i = 0; i < kept; ++i) {
    const size_t at = kept == K ? i : i * (K - 1) / (kept - 1);
    sx.push_back(t.x[at]), sy.push_back(t.y[at]);
  }
  return {sx, sy};
}

// Designs drawn until `screened` meet the requirements and complete the
// cycle (at most 50 draws each), the best `pool` of them by how well their
// placed curve passes through the points in order, best first.
std::vector<Candidate> screen(const TrajectoryObjective& f, const DrawDesign& draw, const SearchRound& round,
                              int pool, int& found) {
  const DesignSpace& d = f.design();
  const size_t np = d.index.size();
  const std::span<const double> lower(d.lower.data(), np), upper(d.upper.data(), np);
  const auto [sx, sy] = screenPoints(f.target());
  std::mt19937_64 rng(round.seed);
  std::vector<Candidate> top;
  found = 0;
  Eigen::MatrixXd c;
  std::vector<double> x(np);
  for (long n = 0; found < round.screened && n < 50L * round.screened; ++n) {
    draw(rng, x);
    if (!f.curve(x, c)) continue;
    ++found;
    const PathAlignment a = alignPath(c, sx, sy, f.placement(x).freedomAt(x, lower, upper));
    if (static_cast<int>(top.size()) == pool && a.match.cost >= top.back().cost) continue;
    if (static_cast<int>(top.size()) == pool) top.pop_back();
    const auto at = std::upper_bound(top.begin(), top.end(), a.match.cost,
                                     [](double v, const Candidate& e) { return v < e.cost; });
    top.insert(at, Candidate{a.match.cost, x, c, a.placement});
  }
  return top;
}

// The agreement rule on an inexact target (minima.hpp): a round of the
// search may end the search when two descents from different starts, one of
// them blind, end at its best objective and it has as many distinct designs
// as asked for. On 20 noisy paths (fourbar9, 0.5 % of the size) this kept
// the exhaustive search's optimum on 19, at a median 23.6 s against 28.1 s.
bool agreed(const SolverOptions& o, const Minima& seen, StageStop& termination) {
  if (o.exhaustive || !seen.bestAgreed() || static_cast<int>(seen.size()) < o.solutions) return false;
  termination = {SynthesisStop::Agreed, termination.text + "; two descents from different starts agree on the best minimum", true};
  return true;
}

}  // namespace

std::optional<std::vector<double>> placedStart(const TrajectoryObjective& f, std::vector<double> x,
                                               const Eigen::MatrixXd& curve, const Similarity& T) {
  const DesignSpace& d = f.design();
  const size_t np = d.index.size();
  const Placement& pl = f.placement(x);
  if (pl.freedom().any()) {
    const CurveOf curveOf = [&f](std::span<const double> y, Eigen::MatrixXd& c) { return f.curve(y, c); };
    const auto y = place(pl, x, curve, T, curveOf, std::span<const double>(d.lower.data(), np),
                         std::span<const double>(d.upper.data(), np));
    if (!y) return std::nullopt;
    x = *y;
  }
  return f.withInstants(x);
}

bool enoughExact(const SolverOptions& o, const Minima& seen) {
  const double exact = o.exactRmse();
  return static_cast<int>(seen.countAtMost(exact * exact)) >= std::max(1, o.solutions);
}

bool screenAndDescend(const TrajectoryObjective& f, const SolverOptions& o, const DrawDesign& draw,
                      const SearchRound& round, BestDesign& best, StageStop& termination, Minima& seen) {
  const SolverOptions each = pathDescent(o);
  int found = 0;
  // the best by cost: four for each descent, as a placed design may leave the box
  const std::vector<Candidate> top = screen(f, draw, round, 4 * round.descents, found);
  int tried = 0;
  for (const Candidate& cand : top) {
    if (tried == round.descents) break;
    const auto placed = placedStart(f, cand.x, cand.curve, cand.placement);
    if (!placed) continue;  // placed outside the box
    std::vector<double> y = *placed;
    StageStop how;
    descend(f, "LM", y, each, how);
    ++tried;
    const double v = f(y, {});
    best.offer(y, v);
    seen.add(y, v, how.stationary, round.blind);
    termination = {how.reason, round.name + ": LM from screened design " + std::to_string(tried) + " of " +
                                   std::to_string(found) + ", " + how.text, how.stationary};
    if (enoughExact(o, seen)) return true;
  }
  // at the round's end, not at its first agreement: two descents agreeing
  // mid-round had settled in a popular local minimum on 2 of 20 noisy paths
  return agreed(o, seen, termination);
}

std::vector<double> pathSearch(const TrajectoryObjective& f, const SolverOptions& o, StageStop& termination,
                               Minima& seen) {
  const DesignSpace& d = f.design();
  const size_t np = d.index.size();
  const int descents = o.multistarts > 0 ? o.multistarts : 24;
  const DrawDesign uniform = [&d, np](std::mt19937_64& rng, std::vector<double>& x) {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (size_t i = 0; i < np; ++i) x[i] = d.lower[i] + u(rng) * (d.upper[i] - d.lower[i]);
  };
  BestDesign best;
  termination = {SynthesisStop::Failed, "no design in the box completes the cycle"};
  for (int k = 0; k <= o.global_restarts; ++k) {
    const SearchRound round{"round " + std::to_string(k + 1), o.seed + static_cast<unsigned long>(k) * 7919,
                            40 * descents, descents, true};
    if (screenAndDescend(f, o, uniform, round, best, termination, seen)) return best.x;
  }
  if (best.x.empty()) best.x = f.withInstants(d.centre());
  return best.x;
}

}  // namespace mechsynth::synth
