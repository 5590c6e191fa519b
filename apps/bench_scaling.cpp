// `mechsynth bench scaling`: the engine's cost per trajectory against the
// model's size, on chains of N parallelogram four-bars (multibody::
// parallelogramChain), timed in one run; the baseline is the smallest chain,
// and the figure of merit the ratio of N = 128 to N = 32 (linear: 4).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <vector>

#include "apps/commands.hpp"
#include "multibody/model/linkage_catalogue.hpp"
#include "multibody/format/linkage_format.hpp"
#include "multibody/integrator/simulator.hpp"

namespace mechsynth::apps {

namespace {

struct ScalingBenchOptions {
  int repeats = 5;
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

}  // namespace

void addScalingBench(CLI::App& bench) {
  auto o = std::make_shared<ScalingBenchOptions>();
  auto* c = bench.add_subcommand("scaling", "engine cost per trajectory against the model's size (four-bar chains)");
  c->add_option("--repeats", o->repeats, "timed runs per size (the median is kept)")->check(CLI::Range(1, 1000));
  c->callback([o] {
    const int rc = runScalingBench(*o);
    if (rc != 0) throw CLI::RuntimeError(rc);
  });
}

}  // namespace mechsynth::apps
