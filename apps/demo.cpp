// `mechsynth demo [--out DIR]`: the whole study in minutes on two cores: a
// training set of the reference four-bar, the paper's three networks
// (lambda = 0, 0.3, 0.9), and the comparison of every method on 100 cases.
// Every step resumes: a rerun after a kill continues where it stopped.
#include <chrono>
#include <filesystem>
#include <iostream>

#include "apps/commands.hpp"
#include "apps/compare.hpp"
#include "apps/train.hpp"
#include "multibody/linkage_format.hpp"
#include "synth/atomic_file.hpp"
#include "synth/dataset.hpp"
#include "synth/paper_case.hpp"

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
  const std::string linkage = (dir / "fourbar_paper.linkage").string(), text = multibody::writeLinkage(model);
  if (!fs::exists(linkage)) synth::writeFileAtomically(linkage, text);

  std::cerr << "[1/3] training set: " << o.sets << " random sets of the reference four-bar\n";
  synth::DatasetOptions d;
  d.mode = synth::DatasetOptions::Mode::Random;
  d.random_count = o.sets, d.seed = o.seed, d.out = (dir / "data").string(), d.threads = o.threads;
  d.progress = o.progress;
  const auto ds = synth::generateDataset(multibody::loadLinkage(linkage), text, linkage, d);
  std::cerr << "      " << ds.valid << " valid, " << ds.singular << " singular (" << elapsed() << " s)\n";

  std::vector<std::string> nets;
  for (size_t k = 0; k < o.lambdas.size(); ++k) {
    TrainJob t;
    t.data = {d.out};
    t.out = (dir / (lambdaLabel(o.lambdas[k]) + ".msnet")).string();
    t.opt.lambda = o.lambdas[k], t.opt.epochs = o.epochs, t.opt.threads = o.threads, t.opt.seed = o.seed;
    t.opt.lr_decay = 0.9;
    t.resume = fs::exists(t.out + ".checkpoint");
    t.progress = o.progress, t.quiet = true;
    std::cerr << "[2/3] network " << k + 1 << "/" << o.lambdas.size() << ": lambda = " << o.lambdas[k] << ", "
              << o.epochs << " epochs\n";
    runTrain(t);
    nets.push_back(t.out);
    std::cerr << "      -> " << t.out << " (" << elapsed() << " s)\n";
  }

  std::cerr << "[3/3] comparison: every method on " << o.cases << " random cases\n";
  CompareJob c;
  c.networks = nets;
  c.out = (dir / "report").string();
  c.opt.cases = o.cases, c.opt.seed = o.seed + 1000, c.opt.threads = o.threads, c.opt.progress = o.progress;
  if (o.sweep) {
    // the folder of the three networks: theirs are taken, not trained again
    c.sweep.data = {d.out}, c.sweep.dir = o.out, c.sweep.epochs = o.epochs;
    c.sweep.threads = o.threads, c.sweep.seed = o.seed, c.sweep.progress = o.progress;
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
