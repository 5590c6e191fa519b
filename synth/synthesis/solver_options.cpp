#include "mechsynth/synth/synthesis/solver_options.hpp"

#include <cmath>

#include "mechsynth/common/errors.hpp"

namespace mechsynth::synth {

bool SolverOptions::isValid(std::string* why) const {
  auto fail = [why](const char* what) { return common::invalid(why, what); };
  if (max_evals < 1) return fail("max_evals must be at least 1");
  if (global_evals < 1) return fail("global_evals must be at least 1");
  if (global_restarts < 0) return fail("global_restarts must not be negative");
  if (multistarts < 0) return fail("multistarts must not be negative (0: the default)");
  if (!(std::isfinite(stop_rmse) && stop_rmse >= 0)) return fail("stop_rmse must be finite and not negative");
  if (!(std::isfinite(coarse_rmse) && coarse_rmse >= 0)) return fail("coarse_rmse must be finite and not negative");
  if (solutions < 1) return fail("solutions must be at least 1");
  if (candidates < 1) return fail("candidates must be at least 1");
  if (start)
    for (double v : *start)
      if (!std::isfinite(v)) return fail("the start must be finite");
  return true;
}

}  // namespace mechsynth::synth
