// Subcommands of the mechsynth command line, one file each.
#pragma once

#include <CLI/CLI.hpp>

namespace mechsynth::apps {

/// `mechsynth bench engine`: engine speed against the closed form.
void addBenchCommand(CLI::App& app);

}  // namespace mechsynth::apps
