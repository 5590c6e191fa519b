#include "mechsynth/synth/synthesis/synthesis_stop.hpp"

#include <sstream>

namespace mechsynth::synth {

const char* synthesisStopName(SynthesisStop s) {
  switch (s) {
    case SynthesisStop::TargetReached: return "target reached";
    case SynthesisStop::Converged: return "converged";
    case SynthesisStop::NoiseLevel: return "noise level";
    case SynthesisStop::Agreed: return "agreed";
    case SynthesisStop::BudgetUsed: return "budget used";
    case SynthesisStop::NetworkEstimate: return "network estimate";
    case SynthesisStop::Singular: return "singular";
    case SynthesisStop::Failed: return "failed";
  }
  return "?";
}

std::string shortNumber(double v) {
  std::ostringstream os;
  os.precision(2);
  os << v;
  return os.str();
}

}  // namespace mechsynth::synth
