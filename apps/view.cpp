// `mechsynth view MODEL [--set NAME=VALUE]... --out PAGE.html`: the run as a
// self-contained animated page (view_scene.cpp, view_page.html).
#include <filesystem>
#include <iostream>
#include <memory>

#include "apps/commands.hpp"
#include "apps/parameter_values.hpp"
#include "apps/view_scene.hpp"
#include "mechsynth/common/atomic_file.hpp"
#include "mechsynth/multibody/format/linkage_format.hpp"

namespace mechsynth::apps {

namespace {

struct ViewOptions {
  std::string model, out;
  std::vector<std::string> sets;
  double rtol = 0, atol = 0;
  int samples = static_cast<int>(kPageSamples);
};

int runView(const ViewOptions& o) {
  using namespace mechsynth::multibody;
  const Model model = loadLinkage(o.model);
  const std::vector<double> p = parameterValues(model, o.sets);
  SimulatorOptions so;
  so.rtol = o.rtol, so.atol = o.atol;
  const SimulationResult r = Simulator(model, so).run(p);
  // A run that stopped early is drawn as far as it went, with where and why.
  const std::string title = std::filesystem::path(o.model).filename().string();
  // more samples than the default asked for let the page grow to about 5 MB
  const Eigen::Index budget = o.samples > kPageSamples ? kLargestPageNumbers : kPageNumbers;
  common::writeFileAtomically(o.out, viewPage(title, {viewScene(model, p, r, title, o.samples, budget)}));
  std::cerr << r.summary.briefReport() << "\n" << "view: " << o.out << "\n";
  if (!r.summary.ok()) throw ExitError(3, "numerical failure: " + r.summary.cause + " (the page shows the motion up to it)");
  return 0;
}

}  // namespace

void addViewCommand(CLI::App& app) {
  auto o = std::make_shared<ViewOptions>();
  auto* cmd = app.add_subcommand("view", "the motion as a self-contained animated HTML page");
  cmd->add_option("model", o->model, "linkage file")->required();
  cmd->add_option("--set", o->sets, "parameter value NAME=VALUE (repeatable)");
  cmd->add_option("--out", o->out, "the page to write (.html)")->required();
  cmd->add_option("--samples", o->samples, "the most samples the page holds (evenly spaced ones of a longer run; above 4000 the page may reach 5 MB)")
      ->check(CLI::Range(2, 1000000));
  cmd->add_option("--rtol", o->rtol, "relative tolerance (default: the analysis's)")->check(CLI::PositiveNumber);
  cmd->add_option("--atol", o->atol, "absolute tolerance on lengths [model length unit]")->check(CLI::PositiveNumber);
  cmd->callback([o] { runView(*o); });
}

}  // namespace mechsynth::apps
