// How a synthesis searches: its budgets, thresholds and seeds.
#pragma once

#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace mechsynth::synth {

struct SolverOptions {
  /// NLopt name (LD_SLSQP, ...) or LM (mechsynth's Levenberg-Marquardt on the
  /// residuals, local methods only); empty: the method's default
  std::string algorithm;
  int max_evals = 300;         ///< local methods
  int global_evals = 3000;     ///< the global search's budget before the local polish
  int global_restarts = 3;     ///< further global searches (other seeds; a path's: rounds) while not converged
  /// Random starts of each multistart round of the global method (its odd
  /// restarts); 0: 16. A path without timing: the descents of each round,
  /// from the best of 40 times as many screened designs; 0: 24.
  int multistarts = 0;
  double stop_rmse = 1e-7;     ///< stop when the RMSE falls below this [length]
  /// local methods and the global search: descend at the objective's coarse
  /// tolerance down to this RMSE [length] first (0: never coarse)
  double coarse_rmse = 1e-3;
  uint64_t seed = 1;           ///< stochastic global methods
  /// The distinct designs the descents found to return, best first
  /// (SynthesisResult::solutions); a path's search runs until it has as many
  /// (on an exact target, as many at the target), or its rounds end.
  int solutions = 1;
  /// A path's search on an inexact target stops at the end of a round once
  /// two descents from different starts (one from a uniform draw) end at its
  /// best objective (SynthesisStop::Agreed); true runs every round instead
  /// (a reference to measure that rule against).
  bool exhaustive = false;
  int candidates = 16;  ///< a path index's nearest designs the surrogate and hybrid methods start from
  std::optional<std::vector<double>> start;  ///< local methods; default the centre of the bounds
  /// The RMSE at which a design counts as exact: 10x the stopping one [length].
  double exactRmse() const { return 10 * stop_rmse; }
  /// Whether an objective (a mean square [length^2]) is at the target: its RMSE within exactRmse().
  bool atTarget(double objective) const { return std::sqrt(objective) <= exactRmse(); }
  /// Whether the options make sense (budgets and counts positive, the RMSE
  /// thresholds finite and non-negative); why not in *why.
  bool isValid(std::string* why) const;
};

}  // namespace mechsynth::synth
