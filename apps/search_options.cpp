#include "apps/search_options.hpp"

#include <string>

#include "apps/commands.hpp"
#include "apps/parameter_values.hpp"

namespace mechsynth::apps {

void addSearchOptions(CLI::App* cmd, synth::SolverOptions& o) {
  const std::string group = "Search";
  cmd->add_option("--max-evals", o.max_evals, "local evaluation budget")->check(CLI::Range(1, 10000000))->group(group);
  cmd->add_option("--budget", o.global_evals, "global evaluation budget")->check(CLI::Range(1, 100000000))->group(group);
  cmd->add_option("--stop-rmse", o.stop_rmse, "stop below this RMSE [the model's length unit]")
      ->check(CLI::PositiveNumber)
      ->group(group);
  cmd->add_option("--coarse-rmse", o.coarse_rmse,
                  "descend at IDAS tolerance 1e-6 down to this RMSE [the model's length unit] before the scoring "
                  "tolerance (0: never)")
      ->check(CLI::NonNegativeNumber)
      ->group(group);
  cmd->add_option("--starts", o.multistarts,
                  "random starts of each multistart round of the global method (default 16); a path without timing: "
                  "LM descents per round from the best of 40 times as many screened designs (default 24)")
      ->check(CLI::Range(1, 1000000))
      ->group(group);
  cmd->add_option("--candidates", o.candidates, "nearest designs of an --index (or --nearest) to start from")
      ->check(CLI::Range(1, 100000))
      ->group(group);
  cmd->add_option("--solutions", o.solutions,
                  "the N best distinct designs the descents found; a path's search runs until it has N at the target "
                  "(or its rounds end)")
      ->check(CLI::Range(1, 1000))
      ->group(group);
  cmd->add_flag("--exhaustive", o.exhaustive,
                "a path on an inexact target: run every round of the search, not only until two descents agree")
      ->group(group);
}

void addRequireOption(CLI::App* cmd, std::vector<std::string>& words) {
  cmd->add_option("--require", words,
                  "what a four-bar must meet, imposed in the search (repeatable): grashof-crank (its crank turns "
                  "fully: s + l <= p + q, the crank the shortest link), grashof-margin=F (p + q - s - l >= F times "
                  "the longest link: away from the change point), min-transmission=DEG (the transmission angle over "
                  "the crank's travel)");
}

synth::DesignRequirements requirementsOf(const std::vector<std::string>& words) {
  synth::DesignRequirements q;
  for (const auto& w : words) {
    const auto eq = w.find('=');
    const std::string key = w.substr(0, eq), value = eq == std::string::npos ? "" : w.substr(eq + 1);
    if (key == "grashof-crank" && eq == std::string::npos) q.grashof_crank = true;
    else if (key == "grashof-margin" && !value.empty()) q.grashof_margin = parseNumber(value, "--require " + w);
    else if (key == "min-transmission" && !value.empty()) q.min_transmission_deg = parseNumber(value, "--require " + w);
    else
      throw ExitError(2, "--require " + w + ": expected grashof-crank, grashof-margin=SHARE or min-transmission=DEG");
  }
  return q;
}

void requireValidSearch(const synth::SolverOptions& o) {
  if (std::string why; !o.isValid(&why)) throw ExitError(2, "the search's options: " + why);
}

}  // namespace mechsynth::apps
