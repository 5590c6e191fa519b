// `mechsynth index-paths MODEL --out FILE [--designs N] [--seed S] ...`:
// the nearest-neighbour inverse of a path (synth/synthesis/path_index.hpp).
// With train-paths' seed and count it files the designs that network was
// trained on, so the two compare on the same data.
#include <chrono>
#include <filesystem>
#include <iostream>

#include "apps/commands.hpp"
#include "mechsynth/multibody/format/linkage_format.hpp"
#include "mechsynth/synth/synthesis/path_index.hpp"

namespace mechsynth::apps {

namespace {

struct IndexPathsJob {
  std::string model, out;
  synth::PathTrainingOptions set;
};

void runIndexPaths(IndexPathsJob& j) {
  const multibody::Model model = multibody::loadLinkage(j.model);
  if (model.outputs().empty()) throw ExitError(2, "'" + j.model + "' has no output point to trace");
  const auto t0 = std::chrono::steady_clock::now();
  const synth::PathIndex idx = [&] {
    try {
      return synth::buildPathIndex(model, j.set);
    } catch (const std::invalid_argument& e) {
      throw ExitError(2, j.model + ": " + e.what());
    }
  }();
  synth::savePathIndex(j.out, idx);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::cout << "path index of '" << j.model << "': " << j.set.designs << " designs (seed " << j.set.seed << "), "
            << idx.entries() << " frames of " << idx.samples << " samples, " << idx.names.size()
            << " shape parameters; " << static_cast<double>(std::filesystem::file_size(j.out)) / 1e6 << " MB in " << s << " s -> " << j.out
            << '\n';
}

}  // namespace

void addIndexPathsCommand(CLI::App& app) {
  auto j = std::make_shared<IndexPathsJob>();
  auto* cmd = app.add_subcommand("index-paths",
                                 "file random designs by their paths: the nearest-neighbour inverse (synth --index)");
  cmd->add_option("model", j->model, "linkage file: its parameters and ranges are what is drawn")
      ->required()->check(CLI::ExistingFile);
  cmd->add_option("--out", j->out, "the index file")->required();
  cmd->add_option("--designs", j->set.designs, "random designs that complete the cycle")->check(CLI::Range(10, 10000000));
  cmd->add_option("--samples", j->set.samples, "samples of the arc-length descriptor")->check(CLI::Range(8, 4096));
  cmd->add_option("--seed", j->set.seed, "seed of the designs (train-paths' seed files the same designs)");
  cmd->add_option("--threads", j->set.threads, "worker threads")->check(CLI::Range(1, 256));
  cmd->add_flag("!--no-progress", j->set.progress, "no progress bar");
  cmd->callback([j] { runIndexPaths(*j); });
}

}  // namespace mechsynth::apps
