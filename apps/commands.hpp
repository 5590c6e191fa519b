// Subcommands of the mechsynth command line, one file each.
#pragma once

#include <cstdio>
#include <stdexcept>
#include <string>

#include <CLI/CLI.hpp>

namespace mechsynth::apps {

/// Ends the program with `code` (2 bad input, 3 numerical failure) and the message on stderr.
struct ExitError : std::runtime_error {
  ExitError(int code_, const std::string& message) : std::runtime_error(message), code(code_) {}
  int code;
};

/// An option's old spelling, kept for a release: hidden from the help, it
/// sets the same value as `new_name` and says so on stderr.
template <class T>
CLI::Option* addOldSpelling(CLI::App* cmd, const std::string& old_name, const std::string& new_name, T& value) {
  return cmd->add_option(old_name, value)->group("")->each([old_name, new_name](const std::string&) {
    std::fprintf(stderr, "note: %s is now %s; the old spelling goes in the next release\n", old_name.c_str(),
                 new_name.c_str());
  });
}

/// `mechsynth bench engine`: engine speed against the closed form.
void addBenchCommand(CLI::App& app);
/// Every integer option of every (sub)command takes digits only: CLI11
/// alone reads `--seed -1` as 2^64 - 1 and `--random 1e20` as 2^63 - 1.
void requireWholeNumbers(CLI::App& app);
/// `mechsynth bench train` (bench_train.cpp), added by addBenchCommand.
void addTrainBench(CLI::App& bench);
/// `mechsynth bench synth` (bench_synth.cpp), added by addBenchCommand.
void addSynthBench(CLI::App& bench);
/// `mechsynth bench ranks` (bench_ranks.cpp, under mpirun), added by addBenchCommand.
void addRanksBench(CLI::App& bench);
/// `mechsynth bench scaling` (bench_scaling.cpp), added by addBenchCommand.
void addScalingBench(CLI::App& bench);
/// `mechsynth simulate MODEL ...`: one run with CSV, JSON and SVG output.
void addSimulateCommand(CLI::App& app);
/// `mechsynth view MODEL --out PAGE.html`: the motion as an animated page (view.cpp).
void addViewCommand(CLI::App& app);
/// `mechsynth dataset MODEL ...`: training sets as .npy files.
void addDatasetCommand(CLI::App& app);
/// `mechsynth train DATA_DIR... --out MODEL`: the inverse network.
void addTrainCommand(CLI::App& app);
/// `mechsynth train-paths MODEL --out NET`: the timing-free network (train_paths.cpp).
void addTrainPathsCommand(CLI::App& app);
/// `mechsynth index-paths MODEL --out FILE`: the nearest-neighbour inverse of a path (index_paths.cpp).
void addIndexPathsCommand(CLI::App& app);
/// `mechsynth synth MODEL --target T.csv --method M`: one synthesis.
void addSynthCommand(CLI::App& app);
/// `mechsynth cognates MODEL --out DIR`: a four-bar's cognates (cognates.cpp).
void addCognatesCommand(CLI::App& app);
/// `mechsynth compare`: every method on the paper's protocol, with a report.
void addCompareCommand(CLI::App& app);
/// `mechsynth demo`: dataset, three networks, comparison, in minutes.
void addDemoCommand(CLI::App& app);

}  // namespace mechsynth::apps
