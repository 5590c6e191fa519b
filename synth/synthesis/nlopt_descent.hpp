// NLopt on the objective, the design scaled to the unit box
// (x = lower + z (upper - lower)); NLopt itself stays out of the headers.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "mechsynth/synth/synthesis/synthesis_stop.hpp"
#include "mechsynth/synth/synthesis/trajectory_objective.hpp"

namespace mechsynth::synth {

/// One run of NLopt's `algorithm` (LD_SLSQP, LN_BOBYQA, GN_CRS2_LM, ...) from
/// x, at most `evals` evaluations, stopping at `stopRmse`; x becomes its
/// result. G_MLSL_LDS polishes with `localName` (default LD_SLSQP).
/// std::invalid_argument for an unknown name, listing the known ones.
void runNlopt(const TrajectoryObjective& f, const std::string& algorithm, std::vector<double>& x, int evals,
              double stopRmse, StageStop& termination, Accuracy accuracy = Accuracy::Scoring,
              const std::string& localName = "");
/// Seeds NLopt's stochastic methods (its generator is global).
void seedNlopt(uint64_t seed);

}  // namespace mechsynth::synth
