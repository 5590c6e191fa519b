// `mechsynth bench train`: the paper network's training throughput (batch
// 64, 2 threads) against the PyTorch peer run in the same invocation, the
// latency of one inference, and the physics term's overhead: epoch time at
// lambda = 0.3 over lambda = 0 on the same valid four-bar sets.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>

#include <nlohmann/json.hpp>

#include "apps/bench_median.hpp"
#include "apps/commands.hpp"
#include "apps/paper_training_data.hpp"
#include "apps/train.hpp"
#include "mechsynth/synth/reference/paper_case.hpp"
#include "mechsynth/synth/synthesis/simulator_physics.hpp"
#include "mechsynth/surrogate/trainer.hpp"

namespace mechsynth::apps {

namespace {

struct TrainBenchOptions {
  int samples = 1280, batch = 64, threads = 2, repeats = 11;  // the median of 11 pair ratios: the host drifts by 10 % from epoch to epoch
  double physics_tol = TrainJob{}.physics_tol;  // what `mechsynth train` uses
  bool peer = true;
  std::string peer_script = MECHSYNTH_SOURCE_DIR "/../shared/peers/torch_paper_net.py";
};

// The peer's best median training samples/s at batch o.batch over three
// runs, or 0 where it cannot run: on this shared host the same peer run
// gives 240 to 610 samples/s minutes apart, and a peer measured below its
// best flatters us.
double peerSamplesPerSecond(const TrainBenchOptions& o, std::vector<double>& medians) {
  namespace fs = std::filesystem;
  if (!o.peer || !fs::exists(o.peer_script)) return 0.0;
  if (std::system("/usr/bin/python3 -c 'import torch' >/dev/null 2>&1") != 0) return 0.0;
  const fs::path json = fs::temp_directory_path() / ("mechsynth_peer_" + std::to_string(::getpid()) + ".json");
  // As the peer's notes say: OpenBLAS instead of Debian's reference BLAS,
  // single-threaded (torch's own --threads split the work; OpenBLAS threads
  // on top of them oversubscribe the cores).
  const std::string cmd = "LD_LIBRARY_PATH=/usr/lib/x86_64-linux-gnu/openblas-pthread OPENBLAS_NUM_THREADS=1"
                          " /usr/bin/python3 '" + o.peer_script + "' --threads " +
                          std::to_string(o.threads) + " --reps 5 --json '" + json.string() + "' >&2";
  for (int run = 0; run < 3; ++run) {
    if (std::system(cmd.c_str()) != 0) return 0.0;
    std::ifstream in(json);
    nlohmann::json j;
    in >> j;
    medians.push_back(j["train"][std::to_string(o.batch)]["median"].get<double>());
  }
  fs::remove(json);
  return *std::max_element(medians.begin(), medians.end());
}

int runTrainBench(const TrainBenchOptions& o) {
  using namespace mechsynth::surrogate;
  const multibody::Model model = synth::paperFourBar();
  const MemoryTrainingData data = paperTrainingData(o.samples, 7);
  multibody::SimulatorOptions so;
  so.rtol = o.physics_tol;
  const synth::SimulatorPhysics physics(model, so);
  auto makeModel = paperSurrogate;
  // alternate the two losses so that both see the same machine noise
  auto epoch = [&](double lambda) {
    SurrogateModel m = makeModel();
    TrainOptions t;
    t.lambda = lambda, t.batch = o.batch, t.threads = o.threads, t.validation_fraction = 0, t.rmse_samples = 0;
    Trainer trainer(m, data, &physics, t);
    trainer.initialise();
    return trainer.trainEpoch();
  };
  std::vector<double> t0, t3;
  int64_t invalid = 0;
  for (int k = 0; k < o.repeats; ++k) {
    t0.push_back(epoch(0.0).train_s);
    const EpochStats s = epoch(0.3);
    t3.push_back(s.train_s), invalid = s.invalid;
  }
  // The overhead as the median of each adjacent pair's ratio: a pair shares
  // the machine's state, which on a shared machine drifts over seconds.
  std::vector<double> ratio;
  for (size_t k = 0; k < t0.size(); ++k) ratio.push_back(t3[k] / t0[k]);
  const double n = static_cast<double>(data.size());
  const double rate = n / benchMedian(t0), overhead = benchMedian(ratio);
  // one trajectory, as a user's query
  SurrogateModel m = makeModel();
  {
    TrainOptions t;
    t.lambda = 0, t.validation_fraction = 0, t.rmse_samples = 0;
    Trainer trainer(m, data, nullptr, t);
    trainer.initialise();
  }
  std::vector<double> infer;
  volatile double sink = 0;
  for (int k = 0; k < 200; ++k) {
    const auto a = std::chrono::steady_clock::now();
    sink = sink + predict(m, data.trajectory(k % data.size()))[0];
    infer.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - a).count());
  }
  const double inferMs = benchMedian(infer);
  std::vector<double> peerRuns;
  const double peer = peerSamplesPerSecond(o, peerRuns);
  std::printf("paper network (%ld weights), batch %d, %d threads, %lld valid four-bar sets, median of %d epochs\n",
              m.net.parameterCount(), o.batch, o.threads, static_cast<long long>(data.size()), o.repeats);
  std::printf("  training, lambda = 0      %8.1f samples/s  (epoch %.3f s)\n", rate, benchMedian(t0));
  std::printf("  training, lambda = 0.3    %8.1f samples/s  (epoch %.3f s; %lld invalid predictions in the last)\n",
              n / benchMedian(t3), benchMedian(t3), static_cast<long long>(invalid));
  std::printf("  physics overhead          %8.3f x  (median of %zu adjacent pairs, %.3f to %.3f; paper: about 5 x)\n",
              overhead, ratio.size(), *std::min_element(ratio.begin(), ratio.end()),
              *std::max_element(ratio.begin(), ratio.end()));
  std::printf("  inference, one trajectory %8.3f ms  (one thread)\n", inferMs);
  if (peer > 0) {
    std::printf("  PyTorch peer, batch %d    %8.1f samples/s  (ratio %.2f; best of 3 runs:", o.batch, peer, rate / peer);
    for (double run : peerRuns) std::printf(" %.1f", run);
    std::printf("; OPENBLAS_NUM_THREADS=1, torch --threads %d)\n", o.threads);
  }
  else std::printf("  PyTorch peer: not run (python3-torch or the peer script missing)\n");
  std::printf("bench train: samples_per_s=%.1f peer_samples_per_s=%.1f infer_one_ms=%.3f physics_overhead=%.3f\n", rate,
              peer, inferMs, overhead);
  return 0;
}

}  // namespace

void addTrainBench(CLI::App& bench) {
  auto o = std::make_shared<TrainBenchOptions>();
  auto* c = bench.add_subcommand("train", "network training and inference vs the PyTorch peer; physics overhead");
  c->add_option("--samples", o->samples, "random valid four-bar sets per epoch")->check(CLI::Range(64, 1000000));
  c->add_option("--batch", o->batch, "batch size")->check(CLI::Range(1, 4096));
  c->add_option("--threads", o->threads, "threads")->check(CLI::Range(1, 256));
  c->add_option("--repeats", o->repeats, "epochs per loss, alternating (medians are kept)")->check(CLI::Range(1, 100));
  c->add_option("--physics-tol", o->physics_tol, "the physics term's IDAS rtol (atol: rtol times the model's size)");
  c->add_flag("!--no-peer", o->peer, "skip the PyTorch peer");
  c->add_option("--peer-script", o->peer_script, "the peer benchmark script");
  c->callback([o] { runTrainBench(*o); });
}

}  // namespace mechsynth::apps
