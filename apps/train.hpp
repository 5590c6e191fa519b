// The training job of `mechsynth train`, callable from `mechsynth demo`.
#pragma once

#include <string>
#include <vector>

#include "mechsynth/surrogate/trainer.hpp"

namespace mechsynth::apps {

struct TrainJob {
  std::vector<std::string> data;  ///< dataset folders
  std::string out, linkage;       ///< model file; linkage file (default: the dataset's)
  std::string init;               ///< warm start from this model file (empty: fresh weights)
  surrogate::TrainOptions opt;
  double physics_tol = 1e-6;
  bool resume = false, progress = true, quiet = false;
  bool check_header_only = false;  ///< the dataset's sizes and shapes, not its checksums
  int mixture = 0;                 ///< > 0: a mixture density network of that many components
  int cvae = 0;                    ///< > 0: a conditional VAE of that many latent dimensions
};

/// Trains (or resumes) up to opt.epochs; writes the model, checkpoint, CSV and
/// SVG; returns every epoch's statistics.
std::vector<surrogate::EpochStats> runTrain(TrainJob& job);

/// The epochs up to c.opt.epochs from fresh weights, a warm start (c.init) or
/// the checkpoint (c.resume), each saved: the model first, then the CSV, the
/// SVG and the checkpoint. `about` is printed first (what is trained on).
std::vector<surrogate::EpochStats> runEpochs(TrainJob& c, surrogate::Trainer& trainer, surrogate::SurrogateModel& m,
                                             const std::string& about);

/// "lambda0.3": how networks are named by their physics weight.
std::string lambdaLabel(double lambda);

}  // namespace mechsynth::apps
