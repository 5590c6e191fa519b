// `mechsynth bench scaling`: the engine's cost per trajectory against the
// model's size, on chains of N parallelogram four-bars (multibody::
// parallelogramChain), timed in one run; the baseline is the smallest chain,
// and the figure of merit the ratio of N = 128 to N = 32 (linear: 4). With
// --whole, the whole simulate (parse, build, analysis, run) up to 4,097
// bodies, the figure of merit t(2048) / t(512).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "apps/commands.hpp"
#include "mechsynth/multibody/model/linkage_catalogue.hpp"
#include "mechsynth/multibody/format/linkage_format.hpp"
#include "mechsynth/multibody/integrator/simulator.hpp"

namespace mechsynth::apps {

namespace {

struct ScalingBenchOptions {
  int repeats = 5;
  bool whole = false;
};

int runScalingBench(const ScalingBenchOptions& o) {
  const int sizes[] = {8, 16, 32, 64, 128};
  std::vector<double> us;
  std::printf("bench scaling: a chain of N parallelogram four-bars, 101 samples, default tolerances; median of %d runs\n",
              o.repeats);
  std::printf("  %5s %7s %7s %12s %12s %10s\n", "N", "bodies", "coords", "us/traj", "us/body", "measure");
  bool ok = true;
  for (int n : sizes) {
    const multibody::Model model = multibody::parseLinkage(multibody::parallelogramChain(n), "chain");
    multibody::Simulator sim(model, {});
    std::vector<double> times;
    multibody::SimulationResult r;
    sim.run({}, r);  // warm: buffers sized
    for (int k = 0; k < o.repeats; ++k) {
      const auto t0 = std::chrono::steady_clock::now();
      sim.run({}, r);
      times.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
    }
    std::sort(times.begin(), times.end());
    const double t = times[times.size() / 2];
    us.push_back(t);
    ok = ok && r.summary.ok() && std::isfinite(r.summary.singularity_measure);
    const int bodies = static_cast<int>(model.bodies().size()) - 1;
    std::printf("  %5d %7d %7d %12.0f %12.1f %10.3g%s\n", n, bodies, model.nq(), t, t / bodies,
                r.summary.singularity_measure, r.summary.ok() ? "" : "  (did not complete)");
  }
  const double ratio = us[4] / us[2];
  std::printf("bench scaling: us_n8=%.0f us_n32=%.0f us_n128=%.0f ratio_128_32=%.2f (linear: 4, target <= 6) %s\n",
              us[0], us[2], us[4], ratio, ok ? "all completed" : "SOME RUN FAILED");
  return ok ? 0 : 3;
}

// The whole simulate of a model's text: parse, build (its rank analysis
// included), the simulator's set-up and one run [ms]; the best of `repeats`.
double wholeSimulateMs(const std::string& text, int repeats, bool* ok) {
  double best = 1e300;
  for (int k = 0; k < repeats; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    const multibody::Model model = multibody::parseLinkage(text, "bench");
    multibody::Simulator sim(model, multibody::SimulatorOptions::outputsOnly());
    const multibody::SimulationResult r = sim.run(model.nominal());
    best = std::min(best, std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    *ok = *ok && r.summary.ok();
  }
  return best;
}

// n cranks, each pinned to ground and driven on its own.
std::string independentCranks(int n) {
  std::string s = "units length mm angle deg time s\nsimulate t = 0 .. 1 samples 10\noutput A0\n";
  for (int i = 0; i < n; ++i) {
    const std::string k = std::to_string(i);
    s += "point O" + k + " = (" + std::to_string(10 * i) + ", 0)\npoint A" + k + " = (" + std::to_string(10 * i) +
         ", 5)\nbody b" + k + " O" + k + " A" + k + "\nrevolute O" + k + " ground b" + k + "\ndrive b" + k +
         " angle = t\n";
  }
  return s;
}

int runWholeScalingBench(const ScalingBenchOptions& o) {
  std::printf("bench scaling --whole: parse, build (rank analysis), set-up and one run of a chain of N parallelogram\n"
              "four-bars, 101 samples, outputs only; best of %d\n", o.repeats);
  std::printf("  %5s %7s %10s %10s\n", "N", "bodies", "ms", "us/body");
  bool ok = true;
  std::vector<double> ms;
  for (int n : {128, 512, 2048}) {
    ms.push_back(wholeSimulateMs(multibody::parallelogramChain(n), o.repeats, &ok));
    std::printf("  %5d %7d %10.1f %10.1f\n", n, 2 * n + 1, ms.back(), 1e3 * ms.back() / (2 * n + 1));
  }
  const double cranks = wholeSimulateMs(independentCranks(2000), 1, &ok);
  std::printf("  2,000 independently driven cranks: %.1f ms (target <= 10,000)\n", cranks);
  std::printf("bench scaling --whole: ms_n128=%.1f ms_n512=%.1f ms_n2048=%.1f ratio_2048_512=%.2f (linear: 4, "
              "target <= 5) cranks_2000_ms=%.1f %s\n",
              ms[0], ms[1], ms[2], ms[2] / ms[1], cranks, ok ? "all completed" : "SOME RUN FAILED");
  return ok ? 0 : 3;
}

}  // namespace

void addScalingBench(CLI::App& bench) {
  auto o = std::make_shared<ScalingBenchOptions>();
  auto* c = bench.add_subcommand("scaling", "engine cost per trajectory against the model's size (four-bar chains)");
  c->add_option("--repeats", o->repeats, "timed runs per size (the median is kept)")->check(CLI::Range(1, 1000));
  c->add_flag("--whole", o->whole,
              "time the whole simulate (parse, build, analysis, run) of chains of 128, 512 and 2,048 four-bars and "
              "of 2,000 independent cranks");
  c->callback([o] {
    const int rc = o->whole ? runWholeScalingBench(*o) : runScalingBench(*o);
    if (rc != 0) throw CLI::RuntimeError(rc);
  });
}

}  // namespace mechsynth::apps
