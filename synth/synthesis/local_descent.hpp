// A local descent on the objective: LM on its residuals (a path's in its
// instants too, along its curved valleys) or an NLopt method, the way down
// at the coarse tolerance and the end at the scoring one.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "mechsynth/synth/synthesis/solver_options.hpp"
#include "mechsynth/synth/synthesis/synthesis_stop.hpp"
#include "mechsynth/synth/synthesis/trajectory_objective.hpp"

namespace mechsynth::synth {

/// A local method by name ("LM", or an NLopt name) from x, at most `evals`
/// evaluations, down to `stopRmse`; x becomes its result.
void runLocal(const TrajectoryObjective& f, const std::string& name, std::vector<double>& x, int evals,
              double stopRmse, StageStop& termination, Accuracy accuracy = Accuracy::Scoring);
/// runLocal, at the coarse tolerance down to o.coarse_rmse, then at the scoring one.
void descend(const TrajectoryObjective& f, const std::string& name, std::vector<double>& x, const SolverOptions& o,
             StageStop& termination);
/// A path's descent options: a longer budget (its valleys are long).
SolverOptions pathDescent(const SolverOptions& o);

/// A timed target's residuals at x against white noise: their mean square
/// over half the mean square of successive differences (about 1 for noise);
/// nothing for targets too sparse to tell.
std::optional<double> noiseRatio(const TrajectoryObjective& f, const std::vector<double>& x);
/// The ratio up to which a minimum's residuals count as noise: a misfit below 0.8 sigma.
constexpr double kNoiseRatio = 1.3;

}  // namespace mechsynth::synth
