// The timed nearest-neighbour inverse (trajectory_index.hpp): its pruned
// search against a full sort of every distance, and in synthesis: on the
// paper's four-bar, 2,000 random sets as the index, the surrogate's answer is
// the nearest set of best simulated fit and the hybrid refines it to the truth.
#include <doctest/doctest.h>

#include <algorithm>
#include <numeric>
#include <random>

#include "mechsynth/multibody/integrator/simulator.hpp"
#include "mechsynth/synth/reference/paper_case.hpp"
#include "mechsynth/synth/synthesis/synthesis.hpp"
#include "mechsynth/synth/synthesis/trajectory_index.hpp"

using namespace mechsynth;

TEST_CASE("trajectory index: the k nearest of a pruned search are those of a full sort (30 queries)") {
  std::mt19937_64 rng(4);
  std::normal_distribution<double> n(0.0, 1.0);
  const int T = 20, N = 500;
  surrogate::MemoryTrainingData data(2 * T, 2);
  std::vector<float> t(2 * T);
  for (int i = 0; i < N; ++i) {
    for (auto& v : t) v = static_cast<float>(n(rng));
    const double p[2] = {static_cast<double>(i), -static_cast<double>(i)};
    data.add(t.data(), p);
  }
  const synth::TrajectoryIndex index(data, {"a", "b"});
  CHECK(index.samples() == T);
  for (int q = 0; q < 30; ++q) {
    for (auto& v : t) v = static_cast<float>(n(rng));
    std::vector<double> d(N, 0.0);
    for (int i = 0; i < N; ++i)
      for (int j = 0; j < 2 * T; ++j) d[i] += std::pow(static_cast<double>(data.trajectory(i)[j]) - t[j], 2);
    std::vector<int> order(N);
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](int a, int b) { return d[a] < d[b]; });
    const int k = 1 + q % 12;
    const auto near = index.nearest(t.data(), k);
    REQUIRE(static_cast<int>(near.size()) == k);
    for (int r = 0; r < k; ++r) {
      CHECK(near[r][0] == order[r]);
      CHECK(near[r][1] == -order[r]);
    }
  }
  CHECK(index.nearest(t.data(), 10 * N).size() == static_cast<size_t>(N));
}

TEST_CASE("hybrid from a trajectory index: the nearest sets ranked by fit, the best refined to the truth") {
  const multibody::Model model = synth::paperFourBar();
  std::mt19937_64 rng(21);
  const auto sets = synth::sampleValidPaperSets(rng, 2003);
  surrogate::MemoryTrainingData data(2 * synth::kPaperSamples, 6);
  multibody::Simulator sim(model, {});
  std::vector<float> traj;
  for (size_t i = 0; i < 2000; ++i) {
    const auto r = sim.run(std::vector<double>(sets[i].begin(), sets[i].end()));
    traj.clear();
    for (Eigen::Index k = 0; k < r.points.rows(); ++k)
      traj.push_back(static_cast<float>(r.points(k, 0))), traj.push_back(static_cast<float>(r.points(k, 1)));
    data.add(traj.data(), sets[i].data());
  }
  std::vector<std::string> names;
  for (const auto& p : model.parameters()) names.push_back(p.name);
  const synth::TrajectoryIndex index(data, names);
  for (size_t c = 2000; c < 2003; ++c) {
    const auto run = sim.run(std::vector<double>(sets[c].begin(), sets[c].end()));
    synth::TargetPoints t;
    for (Eigen::Index k = 0; k < run.points.rows(); ++k)
      t.t.push_back(run.t(k)), t.x.push_back(run.points(k, 0)), t.y.push_back(run.points(k, 1));
    synth::TrajectoryObjective f(model, synth::DesignSpace::all(model), t);
    synth::SolverOptions o;
    o.candidates = 8;
    const synth::SynthesisResult s = synth::synthesise(f, synth::Method::Surrogate, o, nullptr, nullptr, &index);
    CHECK(s.candidates == 8);
    CHECK(s.termination == "the nearest set of best fit");
    // no other of the 8 nearest fits better than the answer
    std::vector<float> q;
    for (size_t k = 0; k < t.t.size(); ++k) q.push_back(static_cast<float>(t.x[k])), q.push_back(static_cast<float>(t.y[k]));
    for (const auto& cand : index.nearest(q.data(), 8)) CHECK(f(cand, {}) >= s.objective * (1 - 1e-12));
    const synth::SynthesisResult h = synth::synthesise(f, synth::Method::Hybrid, o, nullptr, nullptr, &index);
    MESSAGE("one-shot RMSE " << s.rmse << " mm, hybrid " << h.rmse << " mm in " << h.simulator_calls << " calls");
    CHECK(h.rmse < 1e-6);
    CHECK(h.algorithm == "trajectory index + LM");
  }
  // a path is not its kind of target
  synth::TargetPoints path;
  path.timed = false, path.x = {0, 1, 2}, path.y = {0, 1, 0};
  synth::TrajectoryObjective fp(model, synth::DesignSpace::all(model), path);
  CHECK_THROWS_AS(synth::synthesise(fp, synth::Method::Surrogate, {}, nullptr, nullptr, &index), std::invalid_argument);
}
