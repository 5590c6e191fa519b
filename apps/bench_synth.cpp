// `mechsynth bench synth`: the local methods from the centre of the box on
// random cases of the reference four-bar, one case at a time on one core,
// against the scipy least-squares peer (`least_squares`, trf, exact
// closed-form Jacobian, from the centre) run in the same invocation on as
// many cases of its own. Success is the peer's criterion: RMSE < 1e-3 mm.
// With --network, the hybrid too.
#include <array>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <regex>
#include <string>

#include "apps/commands.hpp"
#include "mechsynth/surrogate/model_file.hpp"
#include "mechsynth/synth/comparison/comparison.hpp"
#include "mechsynth/synth/reference/paper_case.hpp"

namespace mechsynth::apps {

namespace {

struct SynthBenchOptions {
  int cases = 100;
  uint64_t seed = 1001;
  bool peer = true;
  std::string network;
  std::string peer_script = MECHSYNTH_SOURCE_DIR "/../shared/peers/scipy_fit_peer.py";
};

struct Figures {
  double success = 0, ms = 0, calls = 0, rmse_max = 0;
};

// Figures of one method over the cases, success as RMSE < 1e-3 mm.
Figures figures(const std::vector<synth::CaseResult>& cases, size_t method) {
  const synth::MethodStats s = synth::summarise(cases, method, "");
  Figures f{0, s.ms_median, s.calls_median, s.rmse_max};
  for (const auto& c : cases) f.success += c.result[method].score < 1e-3 && !c.result[method].singular;
  f.success /= static_cast<double>(cases.size());
  return f;
}

// The peer's "ls:" summary line: success share and median milliseconds per case, or nothing.
std::optional<std::array<double, 2>> runPeer(const SynthBenchOptions& o) {
  namespace fs = std::filesystem;
  if (!o.peer || !fs::exists(o.peer_script)) return std::nullopt;
  if (std::system("/usr/bin/python3 -c 'import scipy' >/dev/null 2>&1") != 0) return std::nullopt;
  const std::string cmd = "OPENBLAS_NUM_THREADS=1 /usr/bin/python3 '" + o.peer_script + "' " +
                          std::to_string(o.cases) + " --no-de 2>&1";
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(cmd.c_str(), "r"), pclose);
  if (!pipe) return std::nullopt;
  std::string out;
  std::array<char, 4096> buf;
  while (fgets(buf.data(), buf.size(), pipe.get())) out += buf.data();
  // ls: success (RMSE<1e-3 mm) 9/10; wall time per case median 0.010 s ...
  const std::regex line(R"(ls: success \(RMSE<1e-3 mm\) (\d+)/(\d+); wall time per case median ([0-9.eE+-]+) s)");
  std::smatch m;
  if (!std::regex_search(out, m, line)) {
    std::fprintf(stderr, "bench synth: the peer's output has no summary line:\n%s", out.c_str());
    return std::nullopt;
  }
  return std::array<double, 2>{std::stod(m[1]) / std::stod(m[2]), 1e3 * std::stod(m[3])};
}

void runSynthBench(const SynthBenchOptions& o) {
  const multibody::Model model = synth::paperFourBar();
  std::optional<surrogate::SurrogateModel> net;
  if (!o.network.empty()) net = surrogate::loadModel(o.network);
  synth::ComparisonOptions co;
  co.cases = o.cases, co.seed = o.seed, co.threads = 1, co.progress = false;
  auto run = [&](synth::Method m, const std::string& alg) {
    co.solver.algorithm = alg;
    return figures(synth::runComparison(model, {{"", m, net ? &*net : nullptr}}, co), 0);
  };
  const Figures slsqp = run(synth::Method::Local, "LD_SLSQP");
  const Figures lm = run(synth::Method::Local, "LM");
  const std::optional<Figures> hybrid = net ? std::optional(run(synth::Method::Hybrid, "")) : std::nullopt;
  const auto peer = runPeer(o);
  std::printf("reference four-bar, %d random cases (seed %llu), one at a time on one core; success: RMSE < 1e-3 mm\n",
              o.cases, static_cast<unsigned long long>(o.seed));
  auto row = [](const char* what, const Figures& f) {
    std::printf("  %-34s %5.1f %% solved, %7.2f ms and %5.0f simulations per case (median), worst RMSE %.2e mm\n",
                what, 100 * f.success, f.ms, f.calls, f.rmse_max);
  };
  row("local LD_SLSQP from the centre", slsqp);
  row("local LM from the centre", lm);
  if (hybrid) row("hybrid (network + LM)", *hybrid);
  if (peer)
    std::printf("  %-34s %5.1f %% solved, %7.2f ms per case (median; closed-form model; its own cases)\n",
                "scipy least_squares peer", 100 * (*peer)[0], (*peer)[1]);
  else
    std::printf("  scipy peer: not run (python3-scipy or the peer script missing)\n");
  const double ps = peer ? (*peer)[0] : 0, pms = peer ? (*peer)[1] : 0;
  // time per case against the peer's, timed in this run (0: no peer)
  auto vsPeer = [&](double ms) { return pms > 0 ? ms / pms : 0.0; };
  std::printf(
      "bench synth: local_success=%.2f local_ms=%.2f lm_success=%.2f lm_ms=%.2f hybrid_success=%.2f hybrid_ms=%.2f "
      "hybrid_max_rmse_mm=%.3g peer_success=%.2f peer_ms=%.2f local_vs_peer=%.2f hybrid_vs_peer=%.2f\n",
      slsqp.success, slsqp.ms, lm.success, lm.ms, hybrid ? hybrid->success : 0, hybrid ? hybrid->ms : 0,
      hybrid ? hybrid->rmse_max : 0, ps, pms, vsPeer(slsqp.ms), hybrid ? vsPeer(hybrid->ms) : 0.0);
}

}  // namespace

void addSynthBench(CLI::App& bench) {
  auto o = std::make_shared<SynthBenchOptions>();
  auto* c = bench.add_subcommand("synth", "local synthesis from the centre vs the scipy least-squares peer");
  c->add_option("--cases", o->cases, "random cases")->check(CLI::Range(1, 100000));
  c->add_option("--seed", o->seed, "seed of the cases");
  c->add_option("--network", o->network, "trained network: also time the hybrid");
  c->add_flag("!--no-peer", o->peer, "skip the scipy peer");
  c->add_option("--peer-script", o->peer_script, "the peer script");
  c->callback([o] { runSynthBench(*o); });
}

}  // namespace mechsynth::apps
