// The search's options, one group that synth and compare share: the same
// names, ranges and help in both.
#pragma once

#include <CLI/CLI.hpp>

#include "mechsynth/synth/synthesis/solver_options.hpp"

namespace mechsynth::apps {

/// --max-evals, --budget, --stop-rmse, --coarse-rmse, --starts,
/// --candidates, --solutions and --exhaustive into o, under the help group
/// "Search".
void addSearchOptions(CLI::App* cmd, synth::SolverOptions& o);

/// Exits 2 with the options' own complaint unless o.isValid().
void requireValidSearch(const synth::SolverOptions& o);

}  // namespace mechsynth::apps
