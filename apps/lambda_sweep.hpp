// The lambda sweep of `mechsynth compare --lambda-sweep` (the paper's open
// question: is there an optimal physics weight?): networks on the same data
// and epochs, one per lambda and seed (the seed draws the first weights and
// the batches), trained or, where the file is already complete, taken; under
// mpirun the ranks share the networks. Each lambda's networks are summarised
// by the mean and spread over the seeds, drawn as a curve with error bars.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace mechsynth::apps {

struct LambdaSweep {
  std::vector<std::string> data;  ///< dataset folders; empty: no sweep
  std::string dir;                ///< where the networks go, named lambdaL.msnet (lambdaL_seedS.msnet for seeds > 1)
  std::vector<double> lambdas{0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0};
  int epochs = 12, threads = 2;
  int seeds = 1;  ///< networks per lambda, of seeds seed, seed + 1, ...
  double lr_decay = 0.9;
  uint64_t seed = 1;
  bool progress = true;
};

struct SweepPoint {
  double lambda = 0;
  uint64_t seed = 1;
  std::string network;                      ///< model file
  double val_rmse_mean = 0, val_rmse_median = 0;  ///< last epoch, validation subset [mm]
  double cases_rmse_median = 0, cases_rmse_p90 = 0;  ///< the network alone on the comparison's cases [mm]
};

/// One lambda's networks over their seeds: mean and sample standard deviation
/// (0 for one seed), and the extremes, of each measure.
struct SweepSummary {
  double lambda = 0;
  int networks = 0;
  struct Spread {
    double mean = 0, sd = 0, min = 0, max = 0;
  } val_rmse_median, val_rmse_mean, cases_rmse_median, cases_rmse_p90;
};

/// Trains each network up to the epochs (resuming a checkpoint); under
/// mpirun rank r trains networks r, r + N, ... alone and every rank returns
/// all of them, in lambda then seed order.
std::vector<SweepPoint> trainSweep(const LambdaSweep& sweep);

/// The points grouped by lambda, in the order of their first appearance.
std::vector<SweepSummary> summariseSweep(const std::vector<SweepPoint>& points);

/// Validation and comparison RMSE (median and mean or p90) against lambda:
/// the mean over the seeds, a bar of one standard deviation either side and
/// each network as a dot.
std::string sweepSvg(const std::vector<SweepPoint>& points, const std::string& unit);

}  // namespace mechsynth::apps
