// `mechsynth bench engine`: median microseconds per 500-sample trajectory of
// the reference four-bar, through IDAS without and with the 6 sensitivities,
// on one core, against the closed form timed in the same run.
// `mechsynth bench dataset`: the dataset job on 1 % of the Table-1 grid.
#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <filesystem>
#include <random>
#include <sched.h>
#include <unistd.h>

#include "apps/bench_median.hpp"
#include "apps/commands.hpp"
#include "mechsynth/multibody/integrator/simulator.hpp"
#include "mechsynth/multibody/format/linkage_format.hpp"
#include "mechsynth/synth/dataset/dataset.hpp"
#include "mechsynth/synth/reference/fourbar_closed_form.hpp"
#include "mechsynth/synth/reference/paper_case.hpp"
#include "mechsynth/synth/dataset/parameter_space.hpp"

namespace mechsynth::apps {

namespace {

struct EngineBenchOptions {
  int cases = 200;
  int repeats = 5;
  unsigned seed = 1;
  double tol = multibody::SimulatorOptions::defaultTolerance(multibody::Analysis::Kinematic);  // rtol (the targets are at the default)
  int cpu = -1;  // the core to run on; -1: the one the bench starts on
};

// Keeps the bench on one core: on a shared host the cores can differ in speed
// by 1.4x for minutes, and a run that migrates mixes them. Returns the core,
// or -1 if the system refused.
int pinToCore(int cpu) {
  if (cpu < 0) cpu = sched_getcpu();
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  return sched_setaffinity(0, sizeof set, &set) == 0 ? cpu : -1;
}

// Median over cases of the best of `repeats` timings of f(case) [us].
template <class F>
double medianMicros(int cases, int repeats, F&& f) {
  std::vector<double> per;
  for (int c = 0; c < cases; ++c) {
    double best = 1e300;
    for (int r = 0; r < repeats; ++r) {
      const auto t0 = std::chrono::steady_clock::now();
      f(c);
      best = std::min(best, std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
    }
    per.push_back(best);
  }
  return benchMedian(per);
}

// The engine's worst errors against the closed form over the sets: the
// positions [mm] (and their median over the sets) and the sensitivities
// (relative to the rms of the closed form's Jacobian).
struct EngineErrors {
  double position = 0.0, median_position = 0.0, sensitivity = 0.0;
};
EngineErrors engineErrors(multibody::Simulator& sim, const synth::FourBarClosedForm& cf,
                          const std::vector<std::array<double, 6>>& sets) {
  multibody::SimulationResult r;
  Eigen::MatrixXd E, J;
  EngineErrors out;
  std::vector<double> perSet;  // each set's largest error [mm]
  for (const auto& p : sets) {
    sim.run(p, r);
    if (!r.summary.ok() || !cf.trajectoryJacobian(p, E, J)) continue;
    perSet.push_back((r.points - E).cwiseAbs().maxCoeff());
    out.position = std::max(out.position, perSet.back());
    const double rmsJ = J.norm() / std::sqrt(static_cast<double>(J.size()));
    for (size_t k = 0; k < r.dpoints.size(); ++k)
      for (Eigen::Index s = 0; s < r.dpoints[k].rows(); ++s)
        for (int x = 0; x < 2; ++x) out.sensitivity = std::max(out.sensitivity, std::abs(r.dpoints[k](s, x) - J(2 * s + x, k)) / rmsJ);
  }
  out.median_position = perSet.empty() ? 0.0 : benchMedian(perSet);
  return out;
}

int runEngineBench(const EngineBenchOptions& o) {
  using namespace mechsynth::multibody;
  const int core = pinToCore(o.cpu);
  if (o.cpu >= 0 && core < 0) {
    std::fprintf(stderr, "bench engine: cannot run on cpu %d\n", o.cpu);
    return 2;
  }
  const Model model = synth::paperFourBar();
  std::mt19937_64 rng(o.seed);
  const auto sets = synth::sampleValidPaperSets(rng, o.cases);
  // E alone, as the dataset job, the physics loss and the fits ask for it.
  SimulatorOptions plainOpt = SimulatorOptions::outputsOnly();
  plainOpt.rtol = o.tol;  // atol: rtol times the model's size
  Simulator plain(model, plainOpt);
  SimulatorOptions sensOpt = plainOpt;
  sensOpt.sensitivities = true;
  Simulator withSens(model, sensOpt);
  const synth::FourBarClosedForm cf;

  long steps = 0, failures = 0;
  volatile double sink = 0.0;
  SimulationResult r;  // reused, as the dataset job does
  const double nosens = medianMicros(o.cases, o.repeats, [&](int c) {
    plain.run(sets[static_cast<size_t>(c)], r);
    sink = sink + r.points(0, 0);
    failures += !r.summary.ok();
    steps += r.summary.steps;
  });
  const double sens = medianMicros(o.cases, o.repeats, [&](int c) {
    withSens.run(sets[static_cast<size_t>(c)], r);
    sink = sink + r.dpoints[0](1, 0);
    failures += !r.summary.ok();
  });
  // What the 500 samples cost: the same runs asked only for their two ends.
  SimulatorOptions endsOpt = plainOpt, endsSensOpt = sensOpt;
  endsOpt.times = endsSensOpt.times = {model.span().t0, model.span().t1};
  Simulator ends(model, endsOpt), endsSens(model, endsSensOpt);
  const double nosensEnds = medianMicros(o.cases, o.repeats, [&](int c) {
    ends.run(sets[static_cast<size_t>(c)], r);
    sink = sink + r.points(0, 0);
  });
  const double sensEnds = medianMicros(o.cases, o.repeats, [&](int c) {
    endsSens.run(sets[static_cast<size_t>(c)], r);
    sink = sink + r.dpoints[0](1, 0);
  });
  Eigen::MatrixXd E, J;
  const double cfPlain = medianMicros(o.cases, o.repeats, [&](int c) {
    cf.trajectory(sets[static_cast<size_t>(c)], E);
    sink = sink + E(1, 0);
  });
  const double cfJac = medianMicros(o.cases, o.repeats, [&](int c) {
    cf.trajectoryJacobian(sets[static_cast<size_t>(c)], E, J);
    sink = sink + J(1, 0);
  });
  // What the time bought: the worst error over the sets against the closed
  // form (untimed), in the units of the engine's accuracy targets (1e-6 mm, 1e-6 of |J|).
  const EngineErrors err = engineErrors(withSens, cf, sets);
  std::printf("reference four-bar, %d random non-singular sets, best of %d, median, one core (%s%d), rtol = %g, atol = rtol x model size\n",
              o.cases, o.repeats, core >= 0 ? "cpu " : "not pinned, ", core >= 0 ? core : sched_getcpu(), o.tol);
  std::printf("  IDAS trajectory              %9.1f us  (%.1f steps)\n", nosens,
              static_cast<double>(steps) / (o.cases * o.repeats));
  std::printf("  IDAS trajectory + 6 sens.    %9.1f us\n", sens);
  std::printf("  of which the 500 samples      %8.1f us / %.1f us (runs asked for t0 and t1 only: %.1f / %.1f us)\n",
              nosens - nosensEnds, sens - sensEnds, nosensEnds, sensEnds);
  std::printf("  closed form trajectory       %9.2f us  (ratio IDAS / closed form %.0f)\n", cfPlain, nosens / cfPlain);
  std::printf("  closed form + Jacobian       %9.2f us  (ratio %.0f)\n", cfJac, sens / cfJac);
  std::printf("  runs that did not complete   %ld\n", failures);
  std::printf("  worst |E - closed form|      %9.2e mm (target 1e-6; median over the sets %.2e)\n", err.position,
              err.median_position);
  std::printf("  worst sensitivity error      %9.2e of rms |J| (target 1e-6)\n", err.sensitivity);
  std::printf("bench engine: nosens_us=%.1f sens_us=%.1f closed_form_us=%.2f closed_form_jac_us=%.2f err_mm=%.2e "
              "sens_rel_err=%.2e\n",
              nosens, sens, cfPlain, cfJac, err.position, err.sensitivity);
  return failures == 0 ? 0 : 3;
}

struct DatasetBenchOptions {
  int shards = 100;  // 1 % of the grid
  int threads = 2;
};

// The Table-1 grid restricted to 1 % by --shard, on 2 threads, I/O included.
int runDatasetBench(const DatasetBenchOptions& b) {
  namespace fs = std::filesystem;
  const multibody::Model model = synth::paperFourBar();
  const fs::path out = fs::temp_directory_path() / ("mechsynth_bench_dataset_" + std::to_string(::getpid()));
  fs::remove_all(out);
  synth::DatasetOptions o;
  o.mode = synth::DatasetOptions::Mode::Grid;
  o.out = out.string();
  o.threads = b.threads;
  o.shard = 0;
  o.shards = b.shards;
  const std::string text = multibody::writeLinkage(model);
  const auto t0 = std::chrono::steady_clock::now();
  const synth::DatasetSummary s = synth::generateDataset(model, text, "(built-in reference four-bar)", o);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  fs::remove_all(out);
  // The baseline in the same run: the closed form over the same sets, one thread.
  const synth::ParameterSpace space = synth::ParameterSpace::grid(model);
  const synth::FourBarClosedForm cf;
  std::array<double, 6> p{};
  Eigen::MatrixXd E;
  int64_t cfValid = 0;
  const auto c0 = std::chrono::steady_clock::now();
  for (int64_t j = 0; j * b.shards < space.size(); ++j) {
    space.at(space.shuffled(j * b.shards), p.data());
    cfValid += cf.trajectory(p, E);
  }
  const double cfWall = std::chrono::duration<double>(std::chrono::steady_clock::now() - c0).count();
  const double grid = 7593750.0;
  const double rate = static_cast<double>(s.requested) / wall;
  const double singular = static_cast<double>(s.singular) / static_cast<double>(s.requested);
  std::printf("reference four-bar, Table-1 grid, shard 0/%d: %lld sets, %lld valid, %lld singular", b.shards,
              static_cast<long long>(s.requested), static_cast<long long>(s.valid), static_cast<long long>(s.singular));
  for (const auto& [cause, n] : s.causes) std::printf(" (%s: %lld)", cause.c_str(), static_cast<long long>(n));
  std::printf("\n  %d threads, %.2f s with I/O; closed-form singular fraction of the whole grid: 0.4735\n", b.threads,
              wall);
  const double ratio = b.threads * wall / cfWall;
  std::printf("  closed form over the same sets, one thread: %.2f s, %lld valid (ratio of the job's thread-seconds, "
              "I/O included: %.1f)\n",
              cfWall, static_cast<long long>(cfValid), ratio);
  std::printf("bench dataset: sims_per_s=%.0f singular_fraction=%.4f full_grid_s=%.0f closed_form_s=%.2f ratio=%.1f\n",
              rate, singular, grid / rate, cfWall, ratio);
  return 0;
}

}  // namespace

void addBenchCommand(CLI::App& app) {
  auto* bench = app.add_subcommand("bench", "benchmarks, each against a baseline timed in the same run");
  bench->require_subcommand(1);
  auto opt = std::make_shared<EngineBenchOptions>();
  auto* engine = bench->add_subcommand("engine", "IDAS engine vs closed form on the reference four-bar");
  engine->add_option("--cases", opt->cases, "random non-singular parameter sets")->check(CLI::Range(1, 100000));
  engine->add_option("--repeats", opt->repeats, "timings per set (the best is kept)")->check(CLI::Range(1, 100));
  engine->add_option("--seed", opt->seed, "random seed");
  engine->add_option("--rtol", opt->tol, "IDAS rtol, atol rtol times the model's size (the training physics term uses 1e-6)")
      ->check(CLI::PositiveNumber);
  addOldSpelling(engine, "--tol", "--rtol", opt->tol)->check(CLI::PositiveNumber);
  engine->add_option("--cpu", opt->cpu, "the core to run on (default: the one it starts on)")->check(CLI::NonNegativeNumber);
  engine->callback([opt] {
    const int rc = runEngineBench(*opt);
    if (rc != 0) throw CLI::RuntimeError(rc);
  });
  auto dopt = std::make_shared<DatasetBenchOptions>();
  auto* dataset = bench->add_subcommand("dataset", "dataset throughput on 1 % of the Table-1 grid");
  dataset->add_option("--shards", dopt->shards, "use shard 0 of this many")->check(CLI::Range(1, 1000000));
  dataset->add_option("--threads", dopt->threads, "worker threads")->check(CLI::Range(1, 256));
  dataset->callback([dopt] { runDatasetBench(*dopt); });
  addTrainBench(*bench);
  addSynthBench(*bench);
  addScalingBench(*bench);
  addRanksBench(*bench);
}

}  // namespace mechsynth::apps
