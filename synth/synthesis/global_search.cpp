#include "mechsynth/synth/synthesis/global_search.hpp"

#include <cmath>
#include <random>

#include "mechsynth/synth/synthesis/local_descent.hpp"
#include "mechsynth/synth/synthesis/nlopt_descent.hpp"
#include "mechsynth/synth/synthesis/path_search.hpp"

namespace mechsynth::synth {

// The global method: its search over the whole box, then the local polish;
// restarted (up to o.global_restarts times) while the result is not
// converged. Even restarts search again with another seed; odd ones run the
// polish from kMultistarts seeded random points of the box instead, since a
// population method can settle, seed after seed, in a wide basin on a bound
// while the answer sits in a narrow one. The starts are drawn from the whole
// box, singular designs too: LM from a singular start follows the penalty
// out. Returns the best design found. (docs/engineering-notes.md, "The
// global search's restarts", has the cases behind the 16 starts.)
std::vector<double> globalSearch(const TrajectoryObjective& f, const std::string& alg, const SolverOptions& o,
                                 StageStop& termination, Minima& seen) {
  if (f.timing()) return pathSearch(f, o, termination, seen);
  const int kMultistarts = o.multistarts > 0 ? o.multistarts : 16;
  BestDesign best;
  auto keep = [&](const std::vector<double>& x, bool stationary) {
    const double v = f(x, {});
    seen.add(x, v, stationary);
    best.offer(x, v);
    return o.atTarget(best.objective);
  };
  const DesignSpace& d = f.design();
  for (int k = 0; k <= o.global_restarts; ++k) {
    const unsigned long seed = o.seed + static_cast<unsigned long>(k) * 7919;
    StageStop first, second;
    if (k % 2 == 1) {
      std::mt19937_64 rng(seed);
      std::uniform_real_distribution<double> u(0.0, 1.0);
      bool done = false;
      for (int j = 0; j < kMultistarts && !done; ++j) {
        std::vector<double> x(d.index.size());
        for (size_t i = 0; i < x.size(); ++i) x[i] = d.lower[i] + u(rng) * (d.upper[i] - d.lower[i]);
        descend(f, "LM", x, o, second);
        done = keep(x, second.stationary);
        termination = {second.reason, "restart " + std::to_string(k) + ": LM from random start " + std::to_string(j + 1) + ", " + second.text};
      }
      if (done) break;
      continue;
    }
    seedNlopt(seed);
    std::vector<double> x = d.centre();
    const Accuracy exploring = o.coarse_rmse > o.stop_rmse ? Accuracy::Coarse : Accuracy::Scoring;
    runNlopt(f, alg, x, o.global_evals, o.stop_rmse, first, exploring);
    descend(f, "LM", x, o, second);
    termination = {second.reason, (k ? "restart " + std::to_string(k) + ": " : std::string()) + first.text + ", then " + second.text};
    if (keep(x, second.stationary)) break;
  }
  return best.x;
}

}  // namespace mechsynth::synth
