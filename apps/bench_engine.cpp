// `mechsynth bench engine`: median microseconds per 500-sample trajectory of
// the reference four-bar, through IDAS without and with the 6 sensitivities,
// on one core, against the closed form timed in the same run.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <random>

#include "apps/commands.hpp"
#include "multibody/simulator.hpp"
#include "synth/fourbar_closed_form.hpp"
#include "synth/paper_case.hpp"

namespace mechsynth::apps {

namespace {

struct EngineBenchOptions {
  int cases = 200;
  int repeats = 5;
  unsigned seed = 1;
};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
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
  return median(per);
}

int runEngineBench(const EngineBenchOptions& o) {
  using namespace mechsynth::multibody;
  const Model model = synth::paperFourBar();
  std::mt19937_64 rng(o.seed);
  const auto sets = synth::sampleValidPaperSets(rng, o.cases);
  SimulatorOptions plainOpt;
  Simulator plain(model, plainOpt);
  SimulatorOptions sensOpt;
  sensOpt.sensitivities = true;
  sensOpt.body_sensitivities = false;  // d E / dp is what is timed
  Simulator withSens(model, sensOpt);
  const synth::FourBarClosedForm cf;

  long steps = 0, failures = 0;
  volatile double sink = 0.0;
  SimulationResult r;  // reused: a dataset generator runs the same way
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
  Eigen::MatrixXd E, J;
  const double cfPlain = medianMicros(o.cases, o.repeats, [&](int c) {
    cf.trajectory(sets[static_cast<size_t>(c)], E);
    sink = sink + E(1, 0);
  });
  const double cfJac = medianMicros(o.cases, o.repeats, [&](int c) {
    cf.trajectoryJacobian(sets[static_cast<size_t>(c)], E, J);
    sink = sink + J(1, 0);
  });
  std::printf("reference four-bar, %d random non-singular sets, best of %d, median, one core\n", o.cases, o.repeats);
  std::printf("  IDAS trajectory              %9.1f us  (%.1f steps)\n", nosens,
              static_cast<double>(steps) / (o.cases * o.repeats));
  std::printf("  IDAS trajectory + 6 sens.    %9.1f us\n", sens);
  std::printf("  closed form trajectory       %9.2f us  (ratio IDAS / closed form %.0f)\n", cfPlain, nosens / cfPlain);
  std::printf("  closed form + Jacobian       %9.2f us  (ratio %.0f)\n", cfJac, sens / cfJac);
  std::printf("  runs that did not complete   %ld\n", failures);
  std::printf("bench engine: nosens_us=%.1f sens_us=%.1f closed_form_us=%.2f closed_form_jac_us=%.2f\n", nosens, sens,
              cfPlain, cfJac);
  return failures == 0 ? 0 : 3;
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
  engine->callback([opt] {
    const int rc = runEngineBench(*opt);
    if (rc != 0) throw CLI::RuntimeError(rc);
  });
}

}  // namespace mechsynth::apps
