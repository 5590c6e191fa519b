// `mechsynth train-paths MODEL --out NET [--designs N] [--views V]
// [--points A B] [--epochs E] ...`: the timing-free surrogate
// (synth/synthesis/path_network.hpp). Its training set is drawn afresh from
// the seed each run (the same bytes on a resume), the network trained on the
// data term alone (a path's shape has no trajectory to simulate against).
#include <iostream>
#include <sstream>

#include "apps/commands.hpp"
#include "apps/mpi_ranks.hpp"
#include "apps/train.hpp"
#include "mechsynth/multibody/format/linkage_format.hpp"
#include "mechsynth/synth/synthesis/path_network.hpp"

namespace mechsynth::apps {

namespace {

struct TrainPathsJob {
  std::string model;
  synth::PathTrainingOptions set;
  TrainJob train;
};

void runTrainPaths(TrainPathsJob& j) {
  const multibody::Model model = multibody::loadLinkage(j.model);
  if (model.outputs().empty()) throw ExitError(2, "'" + j.model + "' has no output point to trace");
  j.set.seed = j.train.opt.seed, j.set.threads = j.train.opt.threads;
  j.set.progress = j.train.progress && worldRanks().root();
  synth::PathTrainingSet set = [&] {
    try {
      return synth::makePathTrainingSet(model, j.set);
    } catch (const std::invalid_argument& e) {
      throw ExitError(2, j.model + ": " + e.what());
    }
  }();
  j.train.opt.ranks = &worldRanks();  // each rank draws the same set; every batch is shared among them
  j.train.opt.lambda = 0.0, j.train.opt.rmse_samples = 0;  // no physics term: a shape is not a timed trajectory
  surrogate::Trainer trainer(set.network, set.data, nullptr, j.train.opt);
  const synth::Placement& pl = set.placement;
  const auto name = [&](int k) { return model.parameters()[static_cast<size_t>(k)].name; };
  std::ostringstream about;
  about << "path network of '" << j.model << "': " << j.set.designs << " random designs, " << set.data.size()
        << " views (" << j.set.points_min << "-" << j.set.points_max << " points each, " << j.set.samples
        << " samples by arc length; " << trainer.trainingSize() << " training, " << trainer.validationSize()
        << " validation)\n  placement: shift " << (pl.shift_x >= 0 ? name(pl.shift_x) + ", " + name(pl.shift_y) : "none")
        << "; rotation " << (pl.angle >= 0 ? name(pl.angle) : "none") << "; scale "
        << (pl.scaled.empty() ? "none" : std::to_string(pl.scaled.size()) + " variables") << "\n  predicts";
  for (size_t k = 0; k < set.network.names.size(); ++k)
    about << ' ' << set.network.names[k] << (set.network.path->sized[k] ? "/size" : "");
  if (set.network.mixture > 0) about << " as a mixture of " << set.network.mixture << " Gaussians (-log p)";
  if (set.network.cvae.latent > 0)
    about << " by a conditional VAE of " << set.network.cvae.latent << " latent dimensions (-ELBO), "
          << set.network.cvae.candidates << " candidates per frame";
  about << "\n  " << j.train.opt.describe() << "; network " << set.network.parameterCount() << " weights\n";
  runEpochs(j.train, trainer, set.network, about.str());
}

}  // namespace

void addTrainPathsCommand(CLI::App& app) {
  auto j = std::make_shared<TrainPathsJob>();
  j->train.opt.epochs = 30;
  auto* cmd = app.add_subcommand("train-paths",
                                 "train the timing-free network (a path's points -> the shape of a mechanism tracing it)");
  cmd->add_option("model", j->model, "linkage file: its parameters and ranges are what the network predicts")
      ->required()->check(CLI::ExistingFile);
  cmd->add_option("--out", j->train.out, "the model file (checkpoint, CSV and SVG beside it)")->required();
  cmd->add_option("--designs", j->set.designs, "random designs that complete the cycle")->check(CLI::Range(10, 10000000));
  cmd->add_option("--views", j->set.views, "point sets drawn of each design")->check(CLI::Range(1, 1000));
  cmd->add_option("--points-min", j->set.points_min, "fewest points of a view")->check(CLI::Range(3, 100000));
  cmd->add_option("--points-max", j->set.points_max, "most points of a view")->check(CLI::Range(3, 100000));
  cmd->add_option("--samples", j->set.samples, "samples of the arc-length descriptor (the network's steps)")
      ->check(CLI::Range(8, 4096));
  cmd->add_option("--mixture", j->set.mixture, "a mixture density network of K components: K candidates per frame (0: a regression)")
      ->check(CLI::Range(0, 64));
  cmd->add_option("--cvae", j->set.cvae, "a conditional VAE of Z latent dimensions: 8 candidates per frame (0: none)")
      ->check(CLI::Range(0, 16));
  cmd->add_option("--epochs", j->train.opt.epochs, "total epochs (a resume runs up to this)")->check(CLI::Range(1, 100000));
  cmd->add_option("--batch", j->train.opt.batch, "batch size")->check(CLI::Range(1, 65536));
  cmd->add_option("--lr", j->train.opt.adam.learning_rate, "Adam learning rate")->check(CLI::PositiveNumber);
  cmd->add_option("--lr-decay", j->train.opt.lr_decay, "learning rate factor per epoch")->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--seed", j->train.opt.seed, "seed of the training set, the weights, the split and the shuffles");
  cmd->add_option("--threads", j->train.opt.threads, "worker threads")->check(CLI::Range(1, 256));
  cmd->add_option("--validation", j->train.opt.validation_fraction, "share of the views held out")->check(CLI::Range(0.0, 0.9));
  cmd->add_flag("--resume", j->train.resume, "continue from NET.checkpoint");
  cmd->add_flag("!--no-progress", j->train.progress, "no progress bar");
  cmd->callback([j] { runTrainPaths(*j); });
}

}  // namespace mechsynth::apps
