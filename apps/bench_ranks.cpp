// `mpirun -np N mechsynth bench ranks`: what the gathers of data-parallel
// training cost, measured, and what they would cost at 8, 64 and 512 ranks.
// One epoch of the paper network at lambda = 0.3 on the ranks gives the step
// time and the gathers' share of it (the baseline is the step itself); the
// trainer's own allgather timed at a few message sizes gives this machine's
// latency and bandwidth. A model of the step then estimates the efficiency:
//   step(N) = ceil(B / N) t_sample + alpha ceil(log2 N) + (N - 1) m / beta
// (each rank receives every other rank's part of m bytes: an allgather;
// equal parts assumed: the wait for the slowest rank is measured, not modelled),
// beside a fixed-order tree sum (2 alpha log2 N + 2 m / beta) that would
// keep the weights reproducible with a cost that does not grow with N.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "apps/bench_median.hpp"
#include "apps/commands.hpp"
#include "apps/mpi_ranks.hpp"
#include "apps/paper_training_data.hpp"
#include "apps/train.hpp"
#include "mechsynth/synth/synthesis/simulator_physics.hpp"
#include "mechsynth/surrogate/trainer.hpp"

namespace mechsynth::apps {

namespace {

struct RanksBenchOptions {
  int samples = 1280, batch = 64, repeats = 30;
  double lambda = 0.3;
  double cluster_latency_us = 2.0, cluster_gbps = 10.0;  // an InfiniBand EDR class network (assumed, not measured)
};

// the median time of one allgather of `bytes` per rank [s], the ranks lined up before each
double gatherSeconds(const common::Ranks& ranks, size_t bytes, int repeats) {
  std::vector<char> mine(bytes, 1), all(bytes * static_cast<size_t>(ranks.size()));
  std::vector<double> t;
  for (int k = 0; k < repeats; ++k) {
    ranks.all(true);
    const auto a = std::chrono::steady_clock::now();
    ranks.allGather(mine.data(), bytes, all.data());
    t.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count());
  }
  // every rank reports the slowest rank's median: the collective ends with it
  const double m = benchMedian(t);
  std::vector<double> each(static_cast<size_t>(ranks.size()));
  ranks.allGather(&m, sizeof m, each.data());
  return *std::max_element(each.begin(), each.end());
}

// What a training step's gather costs: one rank's part [bytes], one
// rank's compute per sample [s], and the allgather's latency alpha [s] and
// bandwidth beta [bytes/s]; comm(N) for N ranks, by allgather or by a
// fixed-order tree sum.
struct GatherCost {
  double record, per_sample, alpha, beta;
  double comm(double ranksN, double a, double b, bool tree) const {
    const double lg = std::ceil(std::log2(ranksN));
    return tree ? 2 * a * lg + 2 * record / b : a * lg + (ranksN - 1) * record / b;
  }
};

// The estimated efficiency at 8, 64 and 512 ranks, here and on a cluster.
void printEfficiency(const RanksBenchOptions& o, const GatherCost& g, double inTraining) {
  const double clusterAlpha = o.cluster_latency_us * 1e-6, clusterBeta = o.cluster_gbps * 1e9;
  auto efficiency = [&](double ranksN, double batch, double a, double b, bool tree, double scale) {
    const double stepN = std::ceil(batch / ranksN) * g.per_sample + scale * g.comm(ranksN, a, b, tree);
    return batch * g.per_sample / (ranksN * stepN);
  };
  std::printf("  estimated efficiency, step(N) = ceil(B/N) t_sample + comm(N); (compute alone at N ranks) / step(N):\n");
  std::printf("    %-60s %8s %8s %8s\n", "", "N = 8", "64", "512");
  struct Row {
    std::string what;
    bool weak, tree, cluster;
    double scale;
  };
  const Row rows[] = {
      {"batch 64, allgather, this machine's alpha and beta", false, false, false, 1.0},
      {"batch 64, the same x " + std::to_string(inTraining).substr(0, 4) + " (gather as measured in training)", false, false, false, inTraining},
      {"batch 64, allgather, cluster network", false, false, true, 1.0},
      {"batch 64 per rank, allgather, cluster network", true, false, true, 1.0},
      {"batch 64 per rank, allgather, cluster, x the training ratio", true, false, true, inTraining},
      {"batch 64 per rank, fixed-order tree sum, cluster", true, true, true, 1.0}};
  for (const auto& r : rows) {
    std::printf("    %-60s", r.what.c_str());
    for (double rn : {8.0, 64.0, 512.0})
      std::printf(" %7.1f%%", 100 * efficiency(rn, r.weak ? o.batch * rn : o.batch, r.cluster ? clusterAlpha : g.alpha,
                                              r.cluster ? clusterBeta : g.beta, r.tree, r.scale));
    std::printf("\n");
  }
  std::printf("    (cluster: alpha %.1f us, beta %.0f GB/s assumed; batch 64 at 512 ranks leaves 448 ranks without a "
              "sample)\n", o.cluster_latency_us, o.cluster_gbps);
}

int runRanksBench(const RanksBenchOptions& o) {
  using namespace mechsynth::surrogate;
  const common::Ranks& ranks = worldRanks();
  if (ranks.size() < 2)
    throw ExitError(2, "bench ranks measures the ranks' gathers: run it under mpirun with 2 ranks or more "
                       "(mpirun -np 2 mechsynth bench ranks)");
  const bool root = ranks.root();
  const multibody::Model model = synth::paperFourBar();
  const MemoryTrainingData data = paperTrainingData(o.samples, 7);
  multibody::SimulatorOptions so;
  so.rtol = TrainJob{}.physics_tol;  // what `mechsynth train` uses
  const synth::SimulatorPhysics physics(model, so);
  SurrogateModel m = paperSurrogate();
  TrainOptions t;
  t.lambda = o.lambda, t.batch = o.batch, t.threads = 1, t.validation_fraction = 0, t.rmse_samples = 0;
  t.ranks = &ranks;
  Trainer trainer(m, data, &physics, t);
  trainer.initialise();
  const EpochStats s = trainer.trainEpoch();
  const double N = ranks.size(), n = static_cast<double>(data.size());
  const double steps = std::ceil(n / o.batch), step = s.train_s / steps, gather = s.exchange_s / steps,
               wait = s.exchange_wait_s / steps;
  const double record = s.exchange_bytes / steps;  // one rank's part of a step's gather [bytes]
  const double perSample = (s.train_s - s.exchange_s - s.exchange_wait_s) / (n / N);  // one rank's compute per sample [s]

  // latency and bandwidth of the trainer's allgather here: t(m) = alpha + (N - 1) m / beta
  const double alpha = gatherSeconds(ranks, 8, 200);
  const auto big = static_cast<size_t>(8 * record);
  const double tRecord = gatherSeconds(ranks, static_cast<size_t>(record), o.repeats),
               tBig = gatherSeconds(ranks, big, o.repeats);
  const double beta = (N - 1) * static_cast<double>(big) / std::max(tBig - alpha, 1e-9);
  if (!root) return 0;

  std::printf("bench ranks: %d ranks x 1 thread, the paper network (%ld weights), lambda %.1f, batch %d, %lld valid "
              "four-bar sets, one epoch\n",
              ranks.size(), m.net.parameterCount(), o.lambda, o.batch, static_cast<long long>(data.size()));
  std::printf("  training step     %8.2f ms  (baseline): compute %.2f ms, gathers %.3f ms = %.2f %% of the step,\n"
              "                    waiting for the slowest rank before them %.2f ms = %.1f %%\n",
              1e3 * step, 1e3 * (step - gather - wait), 1e3 * gather, 100 * gather / step, 1e3 * wait, 100 * wait / step);
  std::printf("  per sample        %8.3f ms  of one rank's compute at lambda %.1f\n", 1e3 * perSample, o.lambda);
  std::printf("  gather, one part  %8.0f bytes per rank per step (a part's counts, then its gradient's floats)\n", record);
  std::printf("  allgather here    8 B: %.1f us (latency alpha); one part: %.1f us; 8 parts: %.1f us -> bandwidth %.2f GB/s\n",
              1e6 * alpha, 1e6 * tRecord, 1e6 * tBig, beta / 1e9);
  // in training the gather takes longer than lined up alone (cold buffers,
  // skew after the line-up): a row scaled by the measured ratio at N ranks
  const GatherCost cost{record, perSample, alpha, beta};
  const double inTraining = gather / cost.comm(N, alpha, beta, false);
  printEfficiency(o, cost, inTraining);
  std::printf("bench ranks: step_ms=%.3f gather_ms=%.4f gather_share=%.5f wait_share=%.4f part_bytes=%.0f alpha_us=%.2f "
              "beta_gbps=%.3f in_training_ratio=%.2f\n",
              1e3 * step, 1e3 * gather, gather / step, wait / step, record, 1e6 * alpha, beta / 1e9, inTraining);
  return 0;
}

}  // namespace

void addRanksBench(CLI::App& bench) {
  auto o = std::make_shared<RanksBenchOptions>();
  auto* c = bench.add_subcommand("ranks", "under mpirun: the training gathers' share of a step, latency and bandwidth, "
                                          "and the efficiency they imply at 8, 64 and 512 ranks");
  c->add_option("--samples", o->samples, "random valid four-bar sets in the epoch")->check(CLI::Range(64, 1000000));
  c->add_option("--batch", o->batch, "batch size")->check(CLI::Range(2, 4096));
  c->add_option("--lambda", o->lambda, "physics weight")->check(CLI::Range(0.0, 1.0));
  c->add_option("--repeats", o->repeats, "allgathers timed per message size (medians are kept)")->check(CLI::Range(3, 100000));
  c->add_option("--cluster-latency-us", o->cluster_latency_us, "the estimate's network latency [us]")->check(CLI::PositiveNumber);
  c->add_option("--cluster-gbps", o->cluster_gbps, "the estimate's network bandwidth [GB/s]")->check(CLI::PositiveNumber);
  c->callback([o] { runRanksBench(*o); });
}

}  // namespace mechsynth::apps
