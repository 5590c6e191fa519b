// `mechsynth train DATA_DIR... --out MODEL [--lambda L] [--epochs E] [--batch B]
// [--lr R] [--seed S] [--threads T] [--resume] [--init NET]`: the inverse network trained on
// datasets of `mechsynth dataset` (see surrogate/trainer.hpp for the loss).
// Beside MODEL: MODEL.checkpoint (after every epoch, atomic; --resume
// continues from it bit-identically), MODEL.epochs.csv and MODEL.loss.svg.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "apps/commands.hpp"
#include "apps/mpi_ranks.hpp"
#include "apps/svg.hpp"
#include "apps/train.hpp"
#include "mechsynth/multibody/format/linkage_format.hpp"
#include "mechsynth/common/atomic_file.hpp"
#include "mechsynth/common/bounded_read.hpp"
#include "mechsynth/synth/dataset/dataset.hpp"
#include "mechsynth/synth/synthesis/model_identity.hpp"
#include "mechsynth/common/progress.hpp"
#include "mechsynth/synth/synthesis/simulator_physics.hpp"
#include "mechsynth/surrogate/trainer.hpp"

namespace mechsynth::apps {

namespace {

// A file the run needs, within its budget (a checkpoint holds the network
// and the optimiser's two moments: some three networks).
std::string readText(const std::string& path, size_t budget, const std::string& what) {
  try {
    return common::readFileBounded(path, budget, what);
  } catch (const common::InputError& e) {
    throw ExitError(2, e.what());
  }
}

std::string csv(const std::vector<surrogate::EpochStats>& h) {
  std::ostringstream os;
  os.precision(9);
  os << "epoch,data_loss,physics_loss,total_loss,invalid_predictions,val_data_loss,val_physics_loss,val_total_loss,"
        "val_rmse_mm,val_rmse_median_mm,val_invalid,learning_rate,train_s,wall_s,samples_per_s\n";
  for (const auto& s : h)
    os << s.epoch << ',' << s.data << ',' << s.physics << ',' << s.total << ',' << s.invalid << ',' << s.val_data
       << ',' << s.val_physics << ',' << s.val_total << ',' << s.val_rmse_mm << ',' << s.val_rmse_median_mm << ','
       << s.val_invalid << ',' << s.learning_rate << ',' << s.train_s << ',' << s.wall_s << ',' << s.samples_per_s
       << '\n';
  return os.str();
}

// Two panels side by side: log10 of the losses, and the validation RMSE.
std::string lossCurves(const std::vector<surrogate::EpochStats>& h, const std::string& what) {
  std::vector<double> e, tr, va, da, ph, rm;
  auto lg = [](double v) { return std::log10(std::max(v, 1e-12)); };
  for (const auto& s : h) {
    e.push_back(s.epoch), tr.push_back(lg(s.total)), va.push_back(lg(s.val_total)), da.push_back(lg(s.data));
    ph.push_back(lg(s.physics)), rm.push_back(s.val_rmse_mm);
  }
  const double e1 = std::max(2.0, e.back());
  std::vector<double> all = tr;
  all.insert(all.end(), va.begin(), va.end());
  all.insert(all.end(), da.begin(), da.end());
  const bool physics = h.front().physics > 0;
  if (physics) all.insert(all.end(), ph.begin(), ph.end());
  const auto [l0, l1] = paddedRange(all);
  SvgCanvas loss(1, e1, l0, l1, 520, 400, false);
  const Style train{"#1f77b4", 2.0, "none", 1.0, ""}, val{"#d62728", 2.0, "none", 1.0, ""},
      data{"#2ca02c", 1.5, "none", 1.0, "5 3"},
      phys{"#9467bd", 1.5, "none", 1.0, "2 2"};
  loss.polyline(e, tr, train), loss.polyline(e, va, val), loss.polyline(e, da, data);
  std::vector<std::pair<std::string, Style>> legend{{"training total", train}, {"validation total", val},
                                                     {"training data term", data}};
  if (physics) loss.polyline(e, ph, phys), legend.emplace_back("training physics term", phys);
  loss.legend(legend);
  loss.title("losses, " + what);
  loss.axisLabels("epoch", "log10 loss");
  const auto [r0, r1] = paddedRange(rm);
  SvgCanvas rmse(1, e1, std::max(0.0, r0), r1, 520, 400, false);
  rmse.polyline(e, rm, val);
  rmse.title("validation trajectory RMSE (mean over the fixed subset)");
  rmse.axisLabels("epoch", "RMSE [the model's length unit]");
  // side by side in one file
  std::string a = loss.str(), b = rmse.str();
  auto inner = [](const std::string& s) {
    const auto open = s.find('>', s.find("<svg")) + 1, close = s.rfind("</svg>");
    return s.substr(open, close - open);
  };
  std::ostringstream os;
  os << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"1220\" height=\"500\" viewBox=\"0 0 1220 500\">\n"
     << "<rect width=\"1220\" height=\"500\" fill=\"white\"/>\n<g>" << inner(a) << "</g>\n<g transform=\"translate(610,0)\">"
     << inner(b) << "</g>\n</svg>\n";
  return os.str();
}

}  // namespace

std::string lambdaLabel(double lambda) {
  std::ostringstream os;
  os << "lambda" << lambda;
  return os.str();
}

std::vector<surrogate::EpochStats> runEpochs(TrainJob& c, surrogate::Trainer& trainer, surrogate::SurrogateModel& m,
                                             const std::string& about) {
  namespace fs = std::filesystem;
  // under MPI rank 0 speaks and writes for all (every rank holds the same weights)
  const bool root = c.opt.ranks == nullptr || c.opt.ranks->root();
  const std::string ckpt = c.out + ".checkpoint", csvPath = c.out + ".epochs.csv", svgPath = c.out + ".loss.svg";
  if (!c.init.empty()) {
    if (fs::absolute(c.init).lexically_normal() == fs::absolute(c.out).lexically_normal())
      throw ExitError(2, "--init '" + c.init + "' is the --out file: the warm start would be overwritten");
    try {
      // the start's bytes, read once, name it in the run's identity: a resume needs the same start
      const std::string bytes = readText(c.init, common::kNetworkFileBudget, "network file");
      trainer.initialiseFrom(surrogate::decodeModel(bytes, c.init), "network " + synth::textHash(bytes));
    } catch (const std::exception& e) {
      throw ExitError(2, "--init: " + std::string(e.what()));
    }
  }
  if (c.resume) {
    if (!fs::exists(ckpt)) throw ExitError(2, "--resume: no checkpoint '" + ckpt + "'");
    try {
      trainer.restore(readText(ckpt, 4 * common::kNetworkFileBudget, "checkpoint"), ckpt);
    } catch (const std::runtime_error& e) {
      throw ExitError(2, std::string(e.what()) + "\n(the options that fix the result must be those of the run resumed)");
    }
    if (root) std::cerr << "resuming after epoch " << trainer.epochsDone() << " from '" << ckpt << "'\n";
  } else {
    if (fs::exists(ckpt))
      throw ExitError(2, "'" + ckpt + "' exists: pass --resume to continue that run, or remove it to start afresh");
    if (c.init.empty()) trainer.initialise();
  }
  std::ostringstream quiet;
  std::ostream& log = !root ? quiet : c.quiet ? std::cerr : std::cout;
  log << about;
  log << "epoch  data_loss  phys_loss  total  invalid | val_total  val_rmse_mm (median)  val_invalid | s  samples/s\n";
  const std::string what = "lambda " + std::to_string(c.opt.lambda).substr(0, 4);
  while (trainer.epochsDone() < c.opt.epochs) {
    common::ProgressBar bar("epoch " + std::to_string(trainer.epochsDone() + 1) + "/" + std::to_string(c.opt.epochs),
                           trainer.trainingSize(), c.progress && root);
    surrogate::EpochStats s;
    try {
      s = trainer.trainEpoch([&](int64_t done, int64_t) { bar.update(done); });
    } catch (const surrogate::TrainingDiverged& e) {
      throw ExitError(3, std::string("training diverged at ") + e.what() +
                             (trainer.epochsDone() ? "; '" + ckpt + "' holds the last good epoch, " +
                                                         std::to_string(trainer.epochsDone())
                                                   : std::string("; no epoch completed")));
    }
    bar.finish(trainer.trainingSize());
    if (!root) continue;
    std::fprintf(c.quiet ? stderr : stdout, "%5d  %9.3e  %9.3e  %9.3e  %5lld | %9.3e  %8.3f (%.3f)  %5lld | %6.1f  %7.0f\n", s.epoch, s.data,
                s.physics, s.total, static_cast<long long>(s.invalid), s.val_total, s.val_rmse_mm,
                s.val_rmse_median_mm, static_cast<long long>(s.val_invalid), s.wall_s, s.samples_per_s);
    if (c.opt.ranks && c.opt.ranks->size() > 1)
      std::fprintf(c.quiet ? stderr : stdout,
                   "       gathers: %.3f s of %.1f s training (%.1f %%), %.0f kB sent per rank; waiting for the slowest "
                   "rank before them %.3f s (%.1f %%)\n",
                   s.exchange_s, s.train_s, 100.0 * s.exchange_s / s.train_s, s.exchange_bytes / 1e3, s.exchange_wait_s,
                   100.0 * s.exchange_wait_s / s.train_s);
    std::fflush(stdout);
    // the model first, the checkpoint last: a kill in between only repeats an epoch
    surrogate::saveModel(c.out, m);
    common::writeFileAtomically(csvPath, csv(trainer.history()));
    common::writeFileAtomically(svgPath, lossCurves(trainer.history(), what));
    common::writeFileAtomically(ckpt, trainer.checkpoint());
  }
  if (!c.quiet && root) std::cout << "model '" << c.out << "', curves '" << svgPath << "', epochs '" << csvPath << "'\n";
  return trainer.history();
}

std::vector<surrogate::EpochStats> runTrain(TrainJob& c) {
  // under mpirun every batch is shared among the ranks (unless the caller
  // gives the job to one process: the lambda sweep's networks)
  if (!c.opt.ranks) c.opt.ranks = &worldRanks();
  const synth::DatasetReader data = [&] {
    try {
      return synth::DatasetReader(c.data, c.check_header_only ? synth::DatasetCheck::Header : synth::DatasetCheck::Full);
    } catch (const std::exception& e) {
      throw ExitError(2, e.what());
    }
  }();
  const std::string linkage = c.linkage.empty() ? data.modelFile() : c.linkage;
  const std::string text = readText(linkage, common::kLinkageFileBudget, "linkage file");
  if (!data.madeFrom(text))
    throw ExitError(2, "'" + linkage + "' is not the linkage file the dataset was made from (its text changed); pass "
                       "the original with --model");
  const multibody::Model model = multibody::loadLinkage(linkage);
  surrogate::SurrogateModel m;
  m.names = data.parameterNames();
  m.lower = data.lower(), m.upper = data.upper();
  m.model_identity = synth::modelIdentity(model);
  if (c.mixture > 0 && c.cvae > 0) throw ExitError(2, "--mixture and --cvae: a network is one or the other");
  m.mixture = c.mixture;
  m.arch.outputs = c.mixture > 0 ? m.mixtureHead().outputs()
                   : c.cvae > 0  ? surrogate::kCvaeFeatures
                                 : static_cast<int>(m.names.size());
  m.arch.steps = static_cast<int>(data.trajectoryFloats() / 2);
  m.net = surrogate::paperNetwork<float>(m.arch);
  if (c.cvae > 0) m.makeCvae({c.cvae, 64, 8});
  multibody::SimulatorOptions so;
  so.rtol = c.physics_tol;
  const synth::SimulatorPhysics physics(model, so);
  surrogate::Trainer trainer(m, data, &physics, c.opt);

  std::ostringstream about;
  about << "training on " << data.size() << " sets (" << trainer.trainingSize() << " training, "
        << trainer.validationSize() << " validation) from";
  for (const auto& d : c.data) about << " '" << d << "'";
  if (c.opt.ranks->size() > 1) about << " on " << c.opt.ranks->size() << " ranks x " << c.opt.threads << " threads";
  about << "\n  " << c.opt.describe() << "\n  physics term: IDAS with sensitivities, rtol = " << c.physics_tol
        << "; network " << m.parameterCount() << " weights\n";
  return runEpochs(c, trainer, m, about.str());
}

void addTrainCommand(CLI::App& app) {
  auto c = std::make_shared<TrainJob>();
  auto* cmd = app.add_subcommand("train", "train the inverse network (trajectory -> parameters) on dataset folders");
  cmd->add_option("data", c->data, "dataset folders of `mechsynth dataset`, read as one")->required();
  cmd->add_option("--out", c->out, "the model file (checkpoint, CSV and SVG beside it)")->required();
  cmd->add_option("--lambda", c->opt.lambda, "weight of the physics term, in [0, 1]")->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--mixture", c->mixture, "a mixture density network of K components: K candidates per target "
                                           "(0: a regression; needs --lambda 0 --rmse-samples 0)")
      ->check(CLI::Range(0, 64));
  cmd->add_option("--cvae", c->cvae, "a conditional VAE of Z latent dimensions: 8 candidates per target "
                                     "(needs --lambda 0 --rmse-samples 0)")
      ->check(CLI::Range(0, 16));
  cmd->add_option("--epochs", c->opt.epochs, "total epochs (a resume runs up to this)")->check(CLI::Range(1, 100000));
  cmd->add_option("--batch", c->opt.batch, "batch size")->check(CLI::Range(1, 65536));
  cmd->add_option("--lr", c->opt.adam.learning_rate, "Adam learning rate")->check(CLI::PositiveNumber);
  cmd->add_option("--lr-decay", c->opt.lr_decay, "learning rate factor per epoch")->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--clip-norm", c->opt.adam.clip_norm, "clip the gradient to this norm (0: off)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--sgd", c->opt.adam.sgd, "plain SGD instead of Adam");
  cmd->add_option("--momentum", c->opt.adam.momentum, "SGD momentum")->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--seed", c->opt.seed, "seed of the weights, the split and the shuffles");
  cmd->add_option("--threads", c->opt.threads, "worker threads")->check(CLI::Range(1, 256));
  cmd->add_option("--validation", c->opt.validation_fraction, "share of the sets held out")->check(CLI::Range(0.0, 0.9));
  cmd->add_option("--rmse-samples", c->opt.rmse_samples, "validation sets simulated for the RMSE")
      ->check(CLI::Range(0, 1000000));
  cmd->add_option("--length-scale", c->opt.length_scale, "s of the physics term [the model's length unit]")->check(CLI::PositiveNumber);
  cmd->add_option("--physics-tol", c->physics_tol, "IDAS rtol of the physics term (atol: rtol times the model's size)")->check(CLI::PositiveNumber);
  cmd->add_option("--model", c->linkage, "the dataset's linkage file (default: the one its meta.json names)");
  cmd->add_flag("--resume", c->resume, "continue from MODEL.checkpoint");
  cmd->add_flag("--quick-check", c->check_header_only,
                "check the dataset's file sizes, shapes and counts, not its checksums (large atlases)");
  cmd->add_option("--init", c->init,
                  "start from this trained network (weights and normalisation; a fresh optimiser and schedule)");
  cmd->add_flag("!--no-progress", c->progress, "no progress bar");
  cmd->callback([c] { runTrain(*c); });
}

}  // namespace mechsynth::apps
