// Why a synthesis, or one stage of it, stopped.
#pragma once

#include <string>

namespace mechsynth::synth {

/// Why a method stopped, for programs; SynthesisResult::termination says it
/// for people (every stage of the method, in order). The reason is the last
/// stage's, except that a design that cannot complete the motion is Singular.
enum class SynthesisStop {
  TargetReached,    ///< the RMSE fell to SolverOptions::stop_rmse
  Converged,        ///< the design or the objective stopped changing (a local minimum, or round-off)
  NoiseLevel,       ///< an inexact dense target: a minimum whose residuals are indistinguishable from noise
  Agreed,           ///< an inexact target: two descents from different starts ended at the same best minimum
  BudgetUsed,       ///< the evaluation budget (or an inner iteration limit) ran out first
  NetworkEstimate,  ///< the surrogate's prediction, not refined
  Singular,         ///< the design stops at a dead centre before the target's end
  Failed,           ///< the optimiser failed or was stopped
};
const char* synthesisStopName(SynthesisStop s);

/// How one stage of a method ended (a descent, a global search): its
/// reason, what people read, and whether it ended at a first-order minimum
/// (the gradient test of levenberg_marquardt.hpp).
struct StageStop {
  SynthesisStop reason = SynthesisStop::Failed;
  std::string text;
  bool stationary = false;
};

/// v with two significant digits, for stop texts.
std::string shortNumber(double v);

}  // namespace mechsynth::synth
