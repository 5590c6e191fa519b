// `mechsynth demo [--out DIR]`: the whole study in minutes on two cores: a
// training set of the reference four-bar, the paper's three networks
// (lambda = 0, 0.3, 0.9), and the comparison of every method on 100 cases.
// Every step resumes: a rerun after a kill continues where it stopped.
#include <chrono>
#include <filesystem>
#include <iostream>

#include "apps/commands.hpp"
#include "apps/compare.hpp"
#include "apps/lambda_sweep.hpp"
#include "mechsynth/multibody/format/linkage_format.hpp"
#include "mechsynth/common/atomic_file.hpp"
#include "mechsynth/synth/dataset/dataset.hpp"
#include "mechsynth/synth/reference/paper_case.hpp"

namespace mechsynth::apps {

namespace {

struct DemoOptions {
  std::string out = "mechsynth-demo";
  int64_t sets = 16000;
  int epochs = 12, cases = 100, threads = 2;
  uint64_t seed = 1;
  std::vector<double> lambdas{0.0, 0.3, 0.9};
  bool progress = true, sweep = false;
};

void runDemo(const DemoOptions& o) {
  namespace fs = std::filesystem;
  const auto t0 = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  fs::create_directories(o.out);
  const fs::path dir(o.out);
  const multibody::Model model = synth::paperFourBar();
  // absolute in meta.json: the demo folder is used from any working directory
  const std::string linkage = fs::absolute(dir / "fourbar_paper.linkage").lexically_normal().string();
  const std::string text = multibody::writeLinkage(model);
  if (!fs::exists(linkage)) common::writeFileAtomically(linkage, text);

  std::cerr << "[1/3] training set: " << o.sets << " random sets of the reference four-bar\n";
  synth::DatasetOptions d;
  d.mode = synth::DatasetOptions::Mode::Random;
  d.random_count = o.sets, d.seed = o.seed, d.out = (dir / "data").string(), d.threads = o.threads;
  d.progress = o.progress;
  const auto ds = synth::generateDataset(multibody::loadLinkage(linkage), text, linkage, d);
  std::cerr << "      " << ds.valid << " valid, " << ds.singular << " singular (" << elapsed() << " s)\n";

  // the paper's three networks: a lambda sweep of their own (trained, or taken when complete)
  LambdaSweep networks;
  networks.data = {d.out}, networks.dir = o.out, networks.lambdas = o.lambdas, networks.epochs = o.epochs;
  networks.threads = o.threads, networks.seed = o.seed, networks.progress = o.progress;
  std::cerr << "[2/3] " << o.lambdas.size() << " networks, " << o.epochs << " epochs each\n";
  std::vector<std::string> nets;
  for (const auto& p : trainSweep(networks)) nets.push_back(p.network);
  std::cerr << "      (" << elapsed() << " s)\n";

  std::cerr << "[3/3] comparison: every method on " << o.cases << " random cases\n";
  CompareJob c;
  c.networks = nets;
  c.out = (dir / "report").string();
  c.opt.cases = o.cases, c.opt.seed = o.seed + 1000, c.opt.threads = o.threads, c.opt.progress = o.progress;
  if (o.sweep) {
    // the same settings and folder: the three networks are taken, not trained again
    c.sweep = networks;
    c.sweep.lambdas = LambdaSweep{}.lambdas;
  }
  const std::string tab = runCompare(c);
  std::cout << "\n" << tab << "\nreport: " << (dir / "report" / "report.md").string() << "; networks and training curves in '"
            << o.out << "' (" << elapsed() << " s in all)\n";
}

}  // namespace

void addDemoCommand(CLI::App& app) {
  auto o = std::make_shared<DemoOptions>();
  auto* cmd = app.add_subcommand("demo", "the paper's study in minutes: data, three networks, every method compared");
  cmd->add_option("--out", o->out, "folder for the data, networks and report (a rerun resumes)");
  cmd->add_option("--sets", o->sets, "random parameter sets drawn (about half are valid)")->check(CLI::Range(200, 100000000));
  cmd->add_option("--epochs", o->epochs, "epochs per network")->check(CLI::Range(1, 100000));
  cmd->add_option("--cases", o->cases, "comparison cases")->check(CLI::Range(1, 1000000));
  cmd->add_option("--threads", o->threads, "threads")->check(CLI::Range(1, 256));
  cmd->add_option("--seed", o->seed, "seed of everything");
  cmd->add_option("--lambda", o->lambdas, "physics weights of the networks")->delimiter(',');
  cmd->add_flag("!--no-progress", o->progress, "no progress bars");
  cmd->add_flag("--lambda-sweep", o->sweep, "also networks for lambda = 0, 0.1, ..., 1 and the RMSE-lambda curve");
  cmd->callback([o] { runDemo(*o); });
}

}  // namespace mechsynth::apps
