// The global method: a search over the whole box, then the local polish.
#pragma once

#include <string>
#include <vector>

#include "mechsynth/synth/synthesis/minima.hpp"
#include "mechsynth/synth/synthesis/solver_options.hpp"
#include "mechsynth/synth/synthesis/synthesis_stop.hpp"
#include "mechsynth/synth/synthesis/trajectory_objective.hpp"

namespace mechsynth::synth {

/// A timed target: NLopt's `algorithm` over the box, then LM, restarted
/// while not converged (global_search.cpp says how); a path: pathSearch.
/// Every descent's end goes into `seen`; returns the best design found.
std::vector<double> globalSearch(const TrajectoryObjective& f, const std::string& algorithm, const SolverOptions& o,
                                 StageStop& termination, Minima& seen);

}  // namespace mechsynth::synth
