// Synthesis on the reference four-bar: the objective's gradient against
// central differences, a singular design scored finite, local methods from
// a nearby start recovering the true set on a dense trajectory and on five
// precision points, and the target file's errors.
#include <doctest/doctest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "mechsynth/multibody/format/linkage_lexer.hpp"
#include "mechsynth/synth/reference/paper_case.hpp"
#include "mechsynth/multibody/integrator/simulator.hpp"
#include "mechsynth/surrogate/init.hpp"
#include "mechsynth/surrogate/trainer.hpp"
#include "mechsynth/synth/synthesis/model_identity.hpp"
#include "mechsynth/synth/synthesis/synthesis.hpp"
#include "scratch_folder.hpp"

using namespace mechsynth;

namespace {

synth::TargetPoints trajectoryOf(const multibody::Model& m, const std::array<double, 6>& p, std::vector<int> keep = {}) {
  multibody::Simulator sim(m, {});
  const auto r = sim.run(p);
  REQUIRE(r.summary.ok());
  synth::TargetPoints t;
  for (Eigen::Index k = 0; k < r.points.rows(); ++k)
    if (keep.empty() || std::find(keep.begin(), keep.end(), static_cast<int>(k)) != keep.end())
      t.t.push_back(r.t(k)), t.x.push_back(r.points(k, 0)), t.y.push_back(r.points(k, 1));
  return t;
}

}  // namespace

TEST_CASE("the objective's gradient agrees with central differences (1e-6 relative), a singular design is finite") {
  const multibody::Model model = synth::paperFourBar();
  std::mt19937_64 rng(3);
  const auto sets = synth::sampleValidPaperSets(rng, 2);
  synth::TrajectoryObjective f(model, synth::DesignSpace::all(model), trajectoryOf(model, sets[0]), 1e-11);
  std::vector<double> x(sets[1].begin(), sets[1].end()), g(6), none;
  const double v = f(x, g);
  CHECK(v > 0);
  double worst = 0, gmax = 0;
  for (size_t j = 0; j < 6; ++j) {
    const double h = 1e-4;
    std::vector<double> a = x, b = x;
    a[j] += h, b[j] -= h;
    const double fd = (f(a, none) - f(b, none)) / (2 * h);
    worst = std::max(worst, std::abs(fd - g[j]));
    gmax = std::max(gmax, std::abs(g[j]));
  }
  CHECK(worst < 1e-6 * gmax);
  // about half the Table-1 box cannot turn the crank 30 degrees: take the first such draw
  multibody::Simulator sim(model, {});
  std::vector<double> bad(6);
  for (int tries = 0; tries < 100; ++tries) {
    for (size_t j = 0; j < 6; ++j)
      bad[j] = std::uniform_real_distribution<double>(synth::kPaperLower[j], synth::kPaperUpper[j])(rng);
    if (!sim.run(bad).summary.ok()) break;
  }
  REQUIRE_FALSE(sim.run(bad).summary.ok());
  const double fb = f(bad, g);
  CHECK(std::isfinite(fb));
  CHECK(fb > v);
  for (double gj : g) CHECK(std::isfinite(gj));
}

TEST_CASE("local methods from a start 5 mm off recover the true set: dense trajectory and five precision points") {
  const multibody::Model model = synth::paperFourBar();
  std::mt19937_64 rng(8);
  const auto sets = synth::sampleValidPaperSets(rng, 3);
  for (const auto& p : sets) {
    std::vector<double> start(p.begin(), p.end());
    for (size_t j = 0; j < 6; ++j) start[j] += j % 2 ? 5.0 : -5.0;
    synth::SolverOptions o;
    o.start = start;
    for (const char* alg : {"LD_SLSQP", "LM"}) {
      CAPTURE(alg);
      o.algorithm = alg;
      synth::TrajectoryObjective dense(model, synth::DesignSpace::all(model), trajectoryOf(model, p));
      const auto r = synth::synthesise(dense, synth::Method::Local, o);
      CHECK(r.rmse < 1e-6);
      CHECK_FALSE(r.singular);
      // reached the stop RMSE (1e-7 mm), or converged there with the design tolerance
      CHECK((r.stop == synth::SynthesisStop::TargetReached || r.stop == synth::SynthesisStop::Converged));
      synth::TrajectoryObjective points(model, synth::DesignSpace::all(model), trajectoryOf(model, p, {0, 120, 250, 380, 499}));
      CHECK_FALSE(points.target().dense);
      const auto q = synth::synthesise(points, synth::Method::Local, o);
      CHECK(q.rmse < 1e-6);
      CHECK(q.simulator_calls > 1);
    }
  }
}

TEST_CASE("target files: t, x, y columns in any order, errors name file, line and column") {
  namespace fs = std::filesystem;
  const fs::path dir = mechsynth::testing::scratchFolder("mechsynth_target");
  auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream(dir / name) << text;
    return (dir / name).string();
  };
  const auto ok = synth::readTarget(write("ok.csv", "y,t,x\n2,0,1\n4,0.5,3\n"));
  CHECK(ok.t == std::vector<double>{0, 0.5});
  CHECK(ok.x == std::vector<double>{1, 3});
  CHECK(ok.y == std::vector<double>{2, 4});
  const std::string noY = write("noy.csv", "t,x\n0,1\n");
  CHECK_THROWS_WITH_AS(synth::readTarget(noY),
                       (noY + ":1:1: the header must name the columns x and y (or P.x, P.y as simulate --csv writes "
                              "them; and t for a timed target); it names 't', 'x'").c_str(),
                       multibody::LinkageError);
  // a simulate --csv file: its first point's columns P.x, P.y (the output points come first)
  const auto simulated = synth::readTarget(write("sim.csv", "t,E.x,E.y,crank.x,crank.y,crank.phi\n0,1,2,0,0,0\n0.5,3,4,0,0,0\n"));
  CHECK(simulated.point == "E");
  CHECK(simulated.x == std::vector<double>{1, 3});
  CHECK(simulated.y == std::vector<double>{2, 4});
  CHECK(simulated.ignored == std::vector<std::string>{"crank.x", "crank.y", "crank.phi"});
  CHECK(ok.point.empty());
  // the names in any case, "time" for t, a spreadsheet's byte-order mark; other columns listed
  const auto spelled = synth::readTarget(write("spelled.csv", "\xEF\xBB\xBFTime, X ,Y,note\n0,1,2,a\n0.5,3,4,b\n"));
  CHECK(spelled.timed);
  CHECK(spelled.t == std::vector<double>{0, 0.5});
  CHECK(spelled.x == std::vector<double>{1, 3});
  CHECK(spelled.ignored == std::vector<std::string>{"note"});
  const auto path = synth::readTarget(write("path.csv", "time_s,x,y\n0,1,2\n1,3,4\n2,5,7\n"));
  CHECK_FALSE(path.timed);
  CHECK(path.ignored == std::vector<std::string>{"time_s"});
  const std::string twice = write("twice.csv", "t,x,X,y\n0,1,1,2\n");
  CHECK_THROWS_WITH_AS(synth::readTarget(twice), (twice + ":1:5: a second column 'X' (the first is 'x')").c_str(),
                       multibody::LinkageError);
  const std::string bad = write("bad.csv", "t,x,y\n0,1,2\n0.5, 1.5x ,3\n");
  CHECK_THROWS_WITH_AS(synth::readTarget(bad), (bad + ":3:5: '1.5x' is not a number").c_str(), multibody::LinkageError);
  const std::string order = write("order.csv", "t,x,y\n0.5,1,2\n0.5,1,2\n");
  CHECK_THROWS_WITH_AS(synth::readTarget(order), (order + ":3:1: times must increase strictly").c_str(),
                       multibody::LinkageError);
  fs::remove_all(dir);
}

TEST_CASE("the coarse objective (rtol 1e-6) is within 2e-4 mm RMSE of the true trajectory, the scoring one within 1e-6") {
  const multibody::Model model = synth::paperFourBar();
  std::mt19937_64 rng(21);
  double worstCoarse = 0, worstFine = 0;
  for (const auto& p : synth::sampleValidPaperSets(rng, 20)) {
    multibody::SimulatorOptions exact;
    exact.rtol = 1e-11;
    const auto r = multibody::Simulator(model, exact).run(p);
    REQUIRE(r.summary.ok());
    synth::TargetPoints t;
    for (Eigen::Index k = 0; k < r.points.rows(); ++k) t.t.push_back(r.t(k)), t.x.push_back(r.points(k, 0)), t.y.push_back(r.points(k, 1));
    synth::TrajectoryObjective f(model, synth::DesignSpace::all(model), t);
    const std::vector<double> x(p.begin(), p.end());
    worstFine = std::max(worstFine, std::sqrt(f(x, {})));
    worstCoarse = std::max(worstCoarse, std::sqrt(f(x, {}, synth::Accuracy::Coarse)));
    CHECK(std::sqrt(f(x, {})) <= worstFine);  // the default is the scoring tolerance
  }
  MESSAGE("worst RMSE against rtol 1e-11: scoring " << worstFine << " mm, coarse " << worstCoarse << " mm");
  CHECK(worstFine < 1e-6);
  CHECK(worstCoarse < 2e-4);  // well below the 1e-3 mm where the descent leaves it
  CHECK(worstCoarse > 10 * worstFine);  // the switch does change the tolerance
}

TEST_CASE("global: the success rate over random cases, the documented hard case among them") {
  // Whether one start finds a narrow basin is chaotic in the integrator's
  // last bits, so the claim is a rate: the default global method on 24
  // cases (23 random valid sets of seed 2027 and case 0 of `compare --seed
  // 1`, whose answer sits at yO2 = 82 while CRS2 + LM kept returning to the
  // bound yO2 = 0) solves at least 22 to 1e-3 mm RMSE (compare's 100 cases:
  // 99-100 %).
  const multibody::Model model = synth::paperFourBar();
  std::mt19937_64 rng(2027);
  std::vector<std::array<double, 6>> cases = synth::sampleValidPaperSets(rng, 23);
  cases.push_back({18.742730161754583, 69.09698509126761, 263.17008653823535, 52.943391978341786, 249.12573592960874,
                   82.02222431200592});
  int solved = 0;
  for (const auto& truth : cases) {
    synth::TrajectoryObjective f(model, synth::DesignSpace::all(model), trajectoryOf(model, truth));
    const auto r = synth::synthesise(f, synth::Method::Global, synth::SolverOptions{});
    MESSAGE(r.termination << ": RMSE " << r.rmse << " mm, " << r.simulator_calls << " simulations");
    if (r.rmse < 1e-3) ++solved;
    if (r.rmse < 1e-3) CHECK(r.stop != synth::SynthesisStop::Failed);
  }
  MESSAGE(solved << " of " << cases.size() << " solved");
  CHECK(solved >= 22);
}

// A mixture network's candidates in the timed hybrid: every component is
// tried in order of its simulated fit until one converges, and counted.
TEST_CASE("hybrid with a mixture network: its candidates ranked by fit, counted, the best refined to the truth") {
  using namespace mechsynth;
  const multibody::Model model = synth::paperFourBar();
  surrogate::SurrogateModel net;
  for (const auto& p : model.parameters()) net.names.push_back(p.name), net.lower.push_back(p.lower), net.upper.push_back(p.upper);
  net.mixture = 4;
  net.arch.steps = synth::kPaperSamples, net.arch.gru1 = 8, net.arch.gru2 = 8, net.arch.filters = 4;
  net.arch.outputs = net.mixtureHead().outputs();
  net.net = surrogate::paperNetwork<float>(net.arch);
  surrogate::initialisePaperNetwork(net.net, net.arch, 9);
  net.input_offset = {150.0, 120.0}, net.input_scale = {100.0, 50.0};
  net.model_identity = synth::modelIdentity(model);
  std::mt19937_64 rng(12);
  for (const auto& truth : synth::sampleValidPaperSets(rng, 3)) {
    const auto run = multibody::Simulator(model, {}).run(std::vector<double>(truth.begin(), truth.end()));
    synth::TargetPoints t;
    for (Eigen::Index k = 0; k < run.points.rows(); ++k)
      t.t.push_back(run.t(k)), t.x.push_back(run.points(k, 0)), t.y.push_back(run.points(k, 1));
    synth::TrajectoryObjective f(model, synth::DesignSpace::all(model), t);
    const synth::SynthesisResult s = synth::synthesise(f, synth::Method::Surrogate, synth::SolverOptions{}, &net);
    CHECK(s.candidates == 4);
    CHECK(s.candidates_complete <= 4);
    // the surrogate's answer is the best-fitting candidate: no other fits better
    std::vector<float> traj;
    for (size_t k = 0; k < t.t.size(); ++k) traj.push_back(static_cast<float>(t.x[k])), traj.push_back(static_cast<float>(t.y[k]));
    const auto cands = surrogate::predictCandidates(net, traj.data());
    REQUIRE(cands.size() == 4);
    for (const auto& c : cands) CHECK(f(c, {}) >= s.objective * (1 - 1e-12));
    CHECK(s.termination == "the network's best candidate");
    const synth::SynthesisResult h = synth::synthesise(f, synth::Method::Hybrid, synth::SolverOptions{}, &net);
    CHECK(h.candidates == 4);
    CHECK(h.rmse < 1e-6);
  }
}
