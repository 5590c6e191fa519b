// Path synthesis without timing (free_timing.hpp): the objective's exact
// gradient in the instants and the parameters against central differences,
// on the nine-variable four-bar at seeded designs with points spread over
// the cycle (the wrap past its end among them); the instants a design starts
// from; a local fit of an untimed path of a known mechanism; the Grashof
// requirement's residuals; and malformed untimed targets.
#include <doctest/doctest.h>

#include <cmath>
#include <random>

#include "mechsynth/multibody/format/linkage_format.hpp"
#include "mechsynth/multibody/format/linkage_lexer.hpp"
#include "mechsynth/synth/comparison/comparison.hpp"
#include "mechsynth/synth/synthesis/synthesis.hpp"

using namespace mechsynth;

namespace {

const std::string kNineBar = std::string(MECHSYNTH_SOURCE_DIR) + "/examples/classical/fourbar9.linkage";

/// N points of the design p's path at the given instants, as an untimed target.
synth::TargetPoints pathOf(const multibody::Model& m, const std::vector<double>& p, const std::vector<double>& at) {
  multibody::SimulatorOptions o;
  o.times = {m.span().t0};  // the motion starts from the assembly at t0
  o.times.insert(o.times.end(), at.begin(), at.end());
  multibody::Simulator sim(m, o);
  const auto r = sim.run(p);
  REQUIRE(r.summary.ok());
  synth::TargetPoints t;
  t.timed = false;
  for (Eigen::Index k = 1; k < r.points.rows(); ++k) t.x.push_back(r.points(k, 0)), t.y.push_back(r.points(k, 1));
  return t;
}

}  // namespace

TEST_CASE("free timing: the gradient in the instants and the parameters agrees with central differences (1e-6)") {
  const multibody::Model m = multibody::loadLinkage(kNineBar);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 4; ++trial) {
    // a target off the design's path: every error non-zero
    const std::vector<double> truth = m.nominal();
    synth::TargetPoints target = pathOf(m, truth, {0.05, 0.2, 0.4, 0.55, 0.7, 0.9});
    for (size_t k = 0; k < target.size(); ++k) target.x[k] += u(rng), target.y[k] += u(rng);
    synth::TrajectoryObjective f(m, synth::DesignSpace::all(m), target, 1e-11, 0.0);
    REQUIRE(f.timing());
    REQUIRE(f.design().size() == 9 + 6);
    std::vector<double> x = truth;
    for (size_t k = 0; k < 6; ++k) x[k] += 0.5 * u(rng);  // the lengths and the coupler point
    x = f.withInstants(x);
    if (trial % 2) x[9] = 0.93;  // the first instant late: the later points wrap past the cycle's end
    std::vector<double> g(x.size()), none;
    const double v = f(x, g);
    const synth::Evaluation e = f.evaluate(x);
    REQUIRE(e.complete);
    CHECK(v == doctest::Approx(e.objective).epsilon(1e-6));  // with and without sensitivities alike
    CHECK(v > 0.0);
    CHECK(e.order_excess == 0.0);
    double worst = 0, gmax = 0;
    for (size_t j = 0; j < x.size(); ++j) {
      const double h = j < 9 ? 1e-4 : 1e-6;
      std::vector<double> a = x, b = x;
      a[j] += h, b[j] -= h;
      const double fd = (f(a, none) - f(b, none)) / (2 * h);
      worst = std::max(worst, std::abs(fd - g[j]));
      gmax = std::max(gmax, std::abs(g[j]));
    }
    CAPTURE(trial);
    MESSAGE("trial " << trial << ": max |grad - fd| = " << worst << " of " << gmax);
    CHECK(worst < 1e-6 * gmax);
  }
}

TEST_CASE("free timing: a local fit recovers an untimed path of a known mechanism, in order") {
  const multibody::Model m = multibody::loadLinkage(kNineBar);
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 3; ++trial) {
    std::vector<double> truth = m.nominal();
    for (size_t k = 0; k < 6; ++k) truth[k] += 2 * u(rng);
    std::vector<double> at;
    for (int k = 0; k < 8; ++k) at.push_back(0.1 * k + 0.05 + 0.02 * u(rng));
    const synth::TargetPoints target = pathOf(m, truth, at);
    synth::TrajectoryObjective f(m, synth::DesignSpace::all(m), target);
    f.requireGrashofCrank();
    synth::SolverOptions o;
    o.algorithm = "LM";
    std::vector<double> start = truth;
    for (size_t k = 0; k < 9; ++k) start[k] += (k < 6 ? 1.5 : 0.03) * u(rng);
    o.start = start;
    const auto r = synth::synthesise(f, synth::Method::Local, o);
    CAPTURE(trial);
    MESSAGE("trial " << trial << ": RMSE " << r.rmse << " mm, SSE " << r.sse << ", " << r.simulator_calls << " runs");
    CHECK(r.rmse < 1e-6);
    CHECK(r.order_excess == 0.0);
    REQUIRE(r.instants.size() == 8);
    const synth::PathDefects d = synth::pathDefects(m, r.parameters, r.order_excess);
    CHECK(d.order_ok);
    CHECK(d.circuit_ok);
    CHECK(d.grashof_crank);
  }
}

TEST_CASE("the four-bar's links and the Grashof crank-rocker residuals, with derivatives against central differences") {
  const multibody::Model m = multibody::loadLinkage(kNineBar);
  const auto shape = synth::fourBarShape(m);
  REQUIRE(shape);
  std::vector<double> p = m.nominal();
  std::vector<int> all(9);
  for (int k = 0; k < 9; ++k) all[static_cast<size_t>(k)] = k;
  Eigen::MatrixXd dl;
  const synth::FourBarLinks l = synth::fourBarLinks(m, *shape, p, all, &dl);
  CHECK(l.ground == doctest::Approx(40).epsilon(1e-12));
  CHECK(l.crank == doctest::Approx(12).epsilon(1e-12));
  CHECK(l.coupler == doctest::Approx(40).epsilon(1e-12));
  CHECK(l.rocker == doctest::Approx(35).epsilon(1e-12));
  CHECK(l.grashofClass() == "crank-rocker");
  for (int k = 0; k < 9; ++k) {
    std::vector<double> a = p, b = p;
    a[static_cast<size_t>(k)] += 1e-6, b[static_cast<size_t>(k)] -= 1e-6;
    const auto la = synth::fourBarLinks(m, *shape, a), lb = synth::fourBarLinks(m, *shape, b);
    const Eigen::Vector4d fd = (Eigen::Vector4d(la.ground, la.crank, la.coupler, la.rocker) -
                                Eigen::Vector4d(lb.ground, lb.crank, lb.coupler, lb.rocker)) / 2e-6;
    CHECK((dl.col(k) - fd).cwiseAbs().maxCoeff() < 1e-7);
  }
  // a crank longer than the rocker: the second residual is the excess
  synth::FourBarLinks long_crank{40, 36, 40, 35};
  CHECK(long_crank.crankRockerExcess()(1) == doctest::Approx(1.0));
  CHECK(long_crank.grashofClass() == "rocker-crank");
  synth::FourBarLinks none{40, 5, 10, 60};
  CHECK_FALSE(none.grashof());
  CHECK(none.grashofClass() == "non-Grashof triple-rocker");
}

TEST_CASE("untimed targets: too few points, a repeated point and a NaN are errors naming the line") {
  auto says = [](const std::string& text, const std::string& where, const std::string& what) {
    try {
      synth::parseTarget(text, "p.csv");
      FAIL("no error for: " << text);
    } catch (const multibody::LinkageError& e) {
      const std::string m = e.what();
      CHECK_MESSAGE(m.rfind(where, 0) == 0, m);
      CHECK_MESSAGE(m.find(what) != std::string::npos, m);
    }
  };
  says("x,y\n1,2\n3,4\n", "p.csv:3:1:", "needs at least 3 points (it has 2)");
  says("x,y\n1,2\n3,4\n3,4\n", "p.csv:4:1:", "repeats the one on line 3");
  says("x,y\n1,2\nnan,4\n5,6\n", "p.csv:3:1:", "'nan' is not a number");
  says("y\n1\n", "p.csv:1:1:", "must name the columns x and y");
  const synth::TargetPoints ok = synth::parseTarget("y,x\n1,2\n3,4\n5,6\n", "p.csv");
  CHECK_FALSE(ok.timed);
  CHECK(ok.size() == 3);
  CHECK(ok.x[2] == 6.0);
}

// Case A of examples/classical/README.md: five timed points, six
// variables, the Grashof crank-rocker imposed; the best SSE known is about
// 7.4e-7 (the targets are rounded to three decimals). Two seeds.
TEST_CASE("classical case A: SSE <= 1e-6 with the Grashof crank-rocker, a crank-rocker found" * doctest::test_suite("slow")) {
  const multibody::Model m = multibody::loadLinkage(kNineBar);
  const synth::TargetPoints target =
      synth::readTarget(std::string(MECHSYNTH_SOURCE_DIR) + "/examples/classical/case_a.csv", &m.span());
  synth::DesignSpace d;
  d.base = m.nominal();  // th0 = x0 = y0 = 0
  for (const char* v : {"r1", "r2", "r3", "r4", "rcx", "rcy"}) {
    d.index.push_back(m.findParameter(v)->value);
    const bool length = v[0] == 'r' && v[1] != 'c';
    d.lower.push_back(length ? 0.0 : -50.0), d.upper.push_back(50.0);
  }
  for (std::uint64_t seed : {1, 2}) {
    synth::TrajectoryObjective f(m, d, target);
    f.requireGrashofCrank();
    synth::SolverOptions o;
    o.seed = seed;
    o.multistarts = 64;
    const auto r = synth::synthesise(f, synth::Method::Global, o);
    const synth::PathDefects defects = synth::pathDefects(m, r.parameters, r.order_excess);
    MESSAGE("seed " << seed << ": SSE " << r.sse << " in " << r.wall_s << " s, " << defects.text());
    CHECK(r.sse <= 1e-6);
    CHECK(defects.grashof_crank);
    CHECK(defects.circuit_ok);
  }
}

// Case B of examples/classical/README.md: six points on a straight
// line without timing, all nine variables, the Grashof crank-rocker and the
// order imposed; the literature reaches SSE about 1e-10 and below. The
// default global search (screened multistart) on the first circuit (the
// second: test_synth_cli.cpp runs the README's command; the README lists
// nine runs, all <= 8.4e-15).
TEST_CASE("classical case B: SSE <= 1e-10 without timing, in order, a Grashof crank-rocker, on the first circuit" * doctest::test_suite("slow")) {
  const std::string dir = std::string(MECHSYNTH_SOURCE_DIR) + "/examples/classical/";
  for (const char* file : {"fourbar9.linkage"}) {
    const multibody::Model m = multibody::loadLinkage(dir + file);
    const synth::TargetPoints target = synth::readTarget(dir + "case_b.csv", &m.span());
    REQUIRE_FALSE(target.timed);
    for (std::uint64_t seed : {1u}) {
      synth::TrajectoryObjective f(m, synth::DesignSpace::all(m), target);
      f.requireGrashofCrank();
      synth::SolverOptions o;
      o.seed = seed;
      const auto r = synth::synthesise(f, synth::Method::Global, o);
      const synth::PathDefects defects = synth::pathDefects(m, r.parameters, r.order_excess);
      MESSAGE(std::string(file) << " seed " << seed << ": SSE " << r.sse << " in " << r.wall_s << " s, " << r.simulator_calls
                   << " simulations, " << defects.text());
      CHECK(r.sse <= 1e-10);
      CHECK(defects.order_ok);
      CHECK(defects.grashof_crank);
      CHECK(defects.circuit_ok);
    }
  }
}

// Random untimed cases (compare --timing free): 10 points at sorted random
// instants of a random valid nine-variable four-bar. Measured on 100 cases
// of seed 1: 98 within 1e-6 of the path's size (README); here 5 cases of
// another seed, at least 4 (a rate, not one lucky case).
TEST_CASE("global on random untimed cases of the nine-variable four-bar: RMSE <= 1e-6 of the path's size on 4 of 5" * doctest::test_suite("slow")) {
  const multibody::Model m = multibody::loadLinkage(kNineBar);
  synth::ComparisonOptions o;
  o.cases = 5;
  o.seed = 21;
  o.free_points = 10;
  o.progress = false;
  const auto cases = synth::runComparison(m, {{"global", synth::Method::Global, nullptr}}, o);
  int solved = 0;
  for (const auto& c : cases) {
    const synth::SynthesisResult& r = c.result.front();
    MESSAGE("size " << c.size << " mm: RMSE " << r.rmse << " mm in " << r.wall_s << " s");
    solved += !r.singular && r.score <= 1e-6 * c.size;
  }
  CHECK(solved >= 4);
}
