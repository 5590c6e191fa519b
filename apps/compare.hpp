// The comparison of `mechsynth compare`, callable from `mechsynth demo`.
#pragma once

#include <string>
#include <vector>

#include "apps/lambda_sweep.hpp"
#include "mechsynth/synth/comparison/comparison.hpp"

namespace mechsynth::apps {

struct CompareJob {
  std::string model;                  ///< linkage file; empty: the built-in reference four-bar
  std::vector<std::string> networks;  ///< model files, labelled by their file names
  std::vector<std::string> indexes;   ///< path index files (index-paths), labelled by their file names
  std::string nearest;                ///< a dataset folder: the timed cases' nearest-neighbour inverse
  std::string out = "report";
  std::vector<std::string> methods{"surrogate", "hybrid", "local", "derivative-free", "global"};
  int overlays = 4;  ///< cases drawn as overlays
  bool view = false;  ///< also each drawn case (and the solutions') as an animated page, every method beside the truth
  LambdaSweep sweep;  ///< with data: one more network per lambda, scored alone, and the RMSE-lambda curve
  synth::ComparisonOptions opt;
  std::vector<std::string> require;  ///< --require's words, as synth's
  std::string timing = "given";  ///< "free": untimed cases of opt.free_points points (default 10)
};

/// Runs the cases, writes report.md, report.json, the SVGs (and with job.view the pages) into job.out;
/// returns the table (markdown).
std::string runCompare(const CompareJob& job);

}  // namespace mechsynth::apps
