// Inexact targets (synthesis.hpp, SynthesisStop::NoiseLevel): the hybrid on
// a timed trajectory of the paper's four-bar with Gaussian noise stops at
// the least-squares optimum without the global search: on 10 random cases
// for each of two noise seeds and two noise levels, its RMSE is within 0.1 %
// of that of LM started at the true design (the optimum near the truth, an
// independent reference), and it stops by the noise rule on at least 9 of
// 10; the same on the offset slider-crank with its shipped network. A
// smooth misfit under the same noise is not noise: there the rule does not
// fire and the global search is called.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "mechsynth/multibody/format/linkage_format.hpp"
#include "mechsynth/surrogate/model_file.hpp"
#include "mechsynth/synth/reference/paper_case.hpp"
#include "mechsynth/synth/synthesis/synthesis.hpp"

using namespace mechsynth;

namespace {

const std::string kNet = std::string(MECHSYNTH_SOURCE_DIR) + "/examples/networks/lambda0.3.msnet";

// The dense trajectory of p, each coordinate moved by N(0, sigma) noise and by a smooth wave of amplitude `wave`.
synth::TargetPoints target(const multibody::Model& m, const std::vector<double>& p, double sigma, double wave,
                           std::mt19937_64& rng) {
  const multibody::SimulationResult r = multibody::Simulator(m, {}).run(p);
  REQUIRE(r.summary.ok());
  synth::TargetPoints t;
  std::normal_distribution<double> g(0.0, sigma);
  const auto S = r.points.rows();
  for (Eigen::Index k = 0; k < S; ++k) {
    const double s = 2.0 * std::numbers::pi * static_cast<double>(k) / static_cast<double>(S - 1);
    t.t.push_back(r.t(k));
    t.x.push_back(r.points(k, 0) + g(rng) + wave * std::sin(s));
    t.y.push_back(r.points(k, 1) + g(rng) + wave * std::cos(2 * s));
  }
  return t;
}

}  // namespace

TEST_CASE("hybrid on noisy timed targets: the least-squares optimum, stopped by the noise rule") {
  const multibody::Model m = synth::paperFourBar();
  const surrogate::SurrogateModel net = surrogate::loadModel(kNet);
  std::mt19937_64 cases(404);
  const auto sets = synth::sampleValidPaperSets(cases, 10);
  for (const double sigma : {0.05, 0.5})
    for (const uint64_t seed : {1u, 2u}) {
      CAPTURE(sigma);
      CAPTURE(seed);
      std::mt19937_64 rng(seed);
      int byNoise = 0;
      for (const auto& truth : sets) {
        const synth::TargetPoints t = target(m, {truth.begin(), truth.end()}, sigma, 0.0, rng);
        synth::TrajectoryObjective f(m, synth::DesignSpace::all(m), t);
        const synth::SynthesisResult h = synth::synthesise(f, synth::Method::Hybrid, {}, &net);
        synth::SolverOptions fromTruth;
        fromTruth.algorithm = "LM";
        fromTruth.start = std::vector<double>(truth.begin(), truth.end());
        const synth::SynthesisResult ref = synth::synthesise(f, synth::Method::Local, fromTruth);
        CHECK(h.rmse <= 1.001 * ref.rmse);
        CHECK(h.rmse >= 0.5 * sigma);  // the noise itself is not fitted
        byNoise += h.stop == synth::SynthesisStop::NoiseLevel;
      }
      CHECK(byNoise >= 9);
    }
}

TEST_CASE("hybrid on a target with a smooth misfit: not noise, the global search is called") {
  const multibody::Model m = synth::paperFourBar();
  const surrogate::SurrogateModel net = surrogate::loadModel(kNet);
  std::mt19937_64 cases(405), rng(3);
  for (const auto& truth : synth::sampleValidPaperSets(cases, 2)) {
    // a 0.3 mm wave under 0.05 mm noise: no four-bar of the box follows it
    const synth::TargetPoints t = target(m, {truth.begin(), truth.end()}, 0.05, 0.3, rng);
    synth::TrajectoryObjective f(m, synth::DesignSpace::all(m), t);
    const synth::SynthesisResult h = synth::synthesise(f, synth::Method::Hybrid, {}, &net);
    CHECK(h.stop != synth::SynthesisStop::NoiseLevel);
    CHECK(h.termination.find("then global") != std::string::npos);
  }
}

TEST_CASE("hybrid on noisy timed targets of the offset slider-crank: the optimum near the truth, by the noise rule") {
  const std::string dir = std::string(MECHSYNTH_SOURCE_DIR) + "/examples/";
  const multibody::Model m = multibody::loadLinkage(dir + "slider_crank_offset.linkage");
  const surrogate::SurrogateModel net = surrogate::loadModel(dir + "networks/slider_crank_offset.msnet");
  std::mt19937_64 cases(406), rng(4);
  multibody::Simulator sim(m, multibody::SimulatorOptions::outputsOnly());
  int tried = 0, byNoise = 0;
  while (tried < 8) {
    std::vector<double> truth;
    for (const auto& q : m.parameters()) truth.push_back(std::uniform_real_distribution<double>(q.lower, q.upper)(cases));
    if (!sim.run(truth).summary.ok()) continue;
    ++tried;
    const synth::TargetPoints t = target(m, truth, 0.05, 0.0, rng);
    synth::TrajectoryObjective f(m, synth::DesignSpace::all(m), t);
    const synth::SynthesisResult h = synth::synthesise(f, synth::Method::Hybrid, {}, &net);
    synth::SolverOptions fromTruth;
    fromTruth.algorithm = "LM";
    fromTruth.start = truth;
    const synth::SynthesisResult ref = synth::synthesise(f, synth::Method::Local, fromTruth);
    CHECK(h.rmse <= 1.001 * ref.rmse);
    byNoise += h.stop == synth::SynthesisStop::NoiseLevel;
  }
  CHECK(byNoise >= 7);
}
