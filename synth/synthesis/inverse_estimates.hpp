// Where the surrogate and hybrid methods start: the estimates of an inverse
// (a trained network, a trajectory index or a path index), checked against
// the model and the target, ranked by a simulation each.
#pragma once

#include <vector>

#include "mechsynth/surrogate/model_file.hpp"
#include "mechsynth/synth/synthesis/minima.hpp"
#include "mechsynth/synth/synthesis/solver_options.hpp"
#include "mechsynth/synth/synthesis/synthesis.hpp"
#include "mechsynth/synth/synthesis/synthesis_stop.hpp"
#include "mechsynth/synth/synthesis/trajectory_objective.hpp"

namespace mechsynth::synth {

struct PathIndex;
class TrajectoryIndex;

/// std::invalid_argument unless the inverses given serve `method` on f's
/// model and kind of target (an index alone serves its kind).
void requireInverseFor(const TrajectoryObjective& f, Method method, const surrogate::SurrogateModel* net,
                       const PathIndex* index, const TrajectoryIndex* nearest);
/// A timed dense target: the network's candidates or the index's nearest
/// sets (o.candidates), best simulated fit first when there are several;
/// r.candidates and r.candidates_complete count them.
std::vector<std::vector<double>> trajectoryCandidates(const TrajectoryObjective& f, const SolverOptions& o,
                                                      const surrogate::SurrogateModel* net,
                                                      const TrajectoryIndex* nearest, SynthesisResult& r);
/// The surrogate and hybrid methods on a path, from a path network's
/// estimates, a path index's nearest designs, or both (inverse_estimates.cpp
/// says how); every descent's end goes into `seen`.
std::vector<double> pathNetworkMethod(const TrajectoryObjective& f, Method method, const SolverOptions& o,
                                      const surrogate::SurrogateModel* net, const PathIndex* index, StageStop& stop,
                                      Minima& seen, SynthesisResult& r);

}  // namespace mechsynth::synth
