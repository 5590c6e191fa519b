// The search's options, one group that synth and compare share: the same
// names, ranges and help in both.
#pragma once

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

#include "mechsynth/synth/synthesis/design_space.hpp"
#include "mechsynth/synth/synthesis/solver_options.hpp"

namespace mechsynth::apps {

/// --max-evals, --budget, --stop-rmse, --coarse-rmse, --starts,
/// --candidates, --solutions and --exhaustive into o, under the help group
/// "Search".
void addSearchOptions(CLI::App* cmd, synth::SolverOptions& o);

/// --require (repeatable) into words: what a four-bar must meet, imposed in
/// the search.
void addRequireOption(CLI::App* cmd, std::vector<std::string>& words);

/// --require's words (grashof-crank, grashof-margin=F, min-transmission=DEG)
/// as requirements; exits 2 on any other.
synth::DesignRequirements requirementsOf(const std::vector<std::string>& words);

/// Exits 2 with the options' own complaint unless o.isValid().
void requireValidSearch(const synth::SolverOptions& o);

}  // namespace mechsynth::apps
