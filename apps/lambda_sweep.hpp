// The lambda sweep of `mechsynth compare --lambda-sweep` (the paper's open
// question: how does the physics weight change the network?): one network
// per lambda on the same data, epochs and seed, trained or, where its file
// is already complete, taken; and the curve of RMSE against lambda.
#pragma once

#include <string>
#include <vector>

namespace mechsynth::apps {

struct LambdaSweep {
  std::vector<std::string> data;  ///< dataset folders; empty: no sweep
  std::string dir;                ///< where the networks go, named lambdaL.msnet
  std::vector<double> lambdas{0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0};
  int epochs = 12, threads = 2;
  double lr_decay = 0.9;
  uint64_t seed = 1;
  bool progress = true;
};

struct SweepPoint {
  double lambda = 0;
  std::string network;                      ///< model file
  double val_rmse_mean = 0, val_rmse_median = 0;  ///< last epoch, validation subset [mm]
  double cases_rmse_median = 0, cases_rmse_p90 = 0;  ///< the network alone on the comparison's cases [mm]
};

/// Trains each lambda's network up to the epochs (resuming a checkpoint).
std::vector<SweepPoint> trainSweep(const LambdaSweep& sweep);

/// Validation and comparison RMSE (median, mean or p90) against lambda.
std::string sweepSvg(const std::vector<SweepPoint>& points);

}  // namespace mechsynth::apps
