// Distinct mechanisms by their fixed pivots, checked against the closed form
// of the nine-variable four-bar (O1 = (x0, y0), O2 = O1 + r1 e^{i th0}, and
// the third focus O3 = O1 + z (O2 - O1) with z = (rcx + i rcy) / r3, the
// coupler point in the coupler's frame), and the hybrid's several exact
// answers on a double-crank, whose three cognates all trace the curve
// from a turning crank.
#include <doctest/doctest.h>

#include <complex>
#include <random>

#include "mechsynth/multibody/format/linkage_format.hpp"
#include "mechsynth/multibody/integrator/simulator.hpp"
#include "mechsynth/surrogate/model_file.hpp"
#include "mechsynth/synth/synthesis/cognates.hpp"
#include "mechsynth/synth/synthesis/distinct_mechanisms.hpp"
#include "mechsynth/synth/synthesis/synthesis.hpp"

using namespace mechsynth;
using Cx = std::complex<double>;

namespace {

const std::string kDir = std::string(MECHSYNTH_SOURCE_DIR) + "/examples/";

// fourbar9's parameters: r1 r2 r3 r4 rcx rcy th0 x0 y0
struct Foci {
  Cx O1, O2, O3;
};
Foci foci(const std::vector<double>& p) {
  const Cx O1(p[7], p[8]), O2 = O1 + std::polar(p[0], p[6]), z = Cx(p[4], p[5]) / p[2];
  return {O1, O2, O1 + z * (O2 - O1)};
}
bool near(const Eigen::Vector2d& v, Cx c, double tol) { return std::abs(Cx(v.x(), v.y()) - c) <= tol; }

// random sets of the model that complete the cycle
std::vector<std::vector<double>> randomSets(const multibody::Model& m, int n, uint64_t seed) {
  const synth::DesignSpace d = synth::DesignSpace::all(m);
  std::mt19937_64 rng(seed);
  multibody::Simulator sim(m, {});
  std::vector<std::vector<double>> sets;
  while (static_cast<int>(sets.size()) < n) {
    std::vector<double> p(d.base);
    for (size_t k = 0; k < d.index.size(); ++k)
      p[static_cast<size_t>(d.index[k])] = std::uniform_real_distribution<double>(d.lower[k], d.upper[k])(rng);
    if (sim.run(p).summary.ok()) sets.push_back(p);
  }
  return sets;
}

}  // namespace

TEST_CASE("fixed pivots: the closed form on both circuits, compared as sets") {
  for (const char* file : {"classical/fourbar9.linkage", "classical/fourbar9_circuit2.linkage"}) {
    const multibody::Model m = multibody::loadLinkage(kDir + file);
    int three = 0;
    for (const auto& p : randomSets(m, 40, 7)) {
      const Foci f = foci(p);
      const auto pivots = synth::fixedPivots(m, p);
      REQUIRE(pivots.size() == 2);
      CHECK(near(pivots[0], f.O1, 1e-12 * std::abs(f.O1) + 1e-12));
      CHECK(near(pivots[1], f.O2, 1e-12 * std::abs(f.O2) + 1e-12));
      // the cognates' pivots: {O1, O3} (left) and {O3, O2} (right)
      const auto cognates = synth::fourBarCognates(m, p);
      REQUIRE(cognates.size() == 2);
      const double tol = 1e-9 * (std::abs(f.O1) + std::abs(f.O2) + std::abs(f.O3));
      const auto left = synth::fixedPivots(cognates[0].model, p), right = synth::fixedPivots(cognates[1].model, p);
      const std::vector<Eigen::Vector2d> O1O3{{f.O1.real(), f.O1.imag()}, {f.O3.real(), f.O3.imag()}},
          O3O2{{f.O2.real(), f.O2.imag()}, {f.O3.real(), f.O3.imag()}};
      CHECK(synth::samePivots(left, O1O3, tol));
      CHECK(synth::samePivots(right, O3O2, tol));
      // one design, counted once; with its cognates three, where the foci lie apart
      const double apart = 0.01 * std::min({std::abs(f.O1 - f.O2), std::abs(f.O3 - f.O1), std::abs(f.O3 - f.O2)});
      const synth::ExactSolutions n = synth::countExactSolutions(m, {p, p}, apart);
      CHECK(n.found == 1);
      CHECK(n.with_cognates == 3);
      three += n.with_cognates == 3;
    }
    CHECK(three == 40);
  }
  // sets compare regardless of order; a pivot more is another mechanism
  const std::vector<Eigen::Vector2d> a{{0, 0}, {1, 0}}, b{{1, 0}, {0, 0}}, c{{0, 0}, {1, 0.5}}, d{{0, 0}, {1, 0}, {2, 0}};
  CHECK(synth::samePivots(a, b, 1e-12));
  CHECK_FALSE(synth::samePivots(a, c, 0.1));
  CHECK(synth::samePivots(a, c, 0.6));
  CHECK_FALSE(synth::samePivots(a, d, 10));
  CHECK(synth::distinctPivotSets({a, b, c, a}, 0.1) == std::vector<size_t>{0, 2});
}

// A double-crank (the ground link shortest, Grashof): its coupler turns
// fully, so every one of its three cognates is driven by a turning crank
// and may trace the ten points in this model's family. The hybrid asked for
// three solutions goes on past the first exact one through the mixture
// network's candidates; every exact design it finds is one of the cognate
// triple (its pivots two of the three foci).
TEST_CASE("hybrid --solutions on a double-crank's path: two or more exact mechanisms, each of its cognate triple") {
  const multibody::Model m = multibody::loadLinkage(kDir + "classical/fourbar9.linkage");
  const surrogate::SurrogateModel net = surrogate::loadModel(kDir + "networks/fourbar9_paths_mixture8.msnet");
  const std::vector<double> truth{27.57, 38.16, 46.48, 53.81, 20.77, -16.65, 0.07, -42.84, -0.67};
  multibody::SimulatorOptions so;
  for (const int k : {0, 3, 40, 75, 110, 150, 190, 230, 270, 300, 340}) so.times.push_back(k / 360.0);
  const auto run = multibody::Simulator(m, so).run(truth);
  REQUIRE(run.summary.ok());
  synth::TargetPoints target;
  target.timed = false;
  for (Eigen::Index k = 1; k < run.points.rows(); ++k) target.x.push_back(run.points(k, 0)), target.y.push_back(run.points(k, 1));
  const Eigen::MatrixXd pts = run.points.bottomRows(10).leftCols(2);
  const double size = std::sqrt((pts.rowwise() - pts.colwise().mean()).rowwise().squaredNorm().mean());
  synth::TrajectoryObjective f(m, synth::DesignSpace::all(m), target);
  synth::SolverOptions o;
  o.solutions = 3;
  const synth::SynthesisResult r = synth::synthesise(f, synth::Method::Hybrid, o, &net);
  REQUIRE(r.solutions.size() == 3);
  const Foci F = foci(truth);
  const std::vector<std::vector<Eigen::Vector2d>> triple{
      {{F.O1.real(), F.O1.imag()}, {F.O2.real(), F.O2.imag()}},
      {{F.O1.real(), F.O1.imag()}, {F.O3.real(), F.O3.imag()}},
      {{F.O3.real(), F.O3.imag()}, {F.O2.real(), F.O2.imag()}}};
  std::vector<std::vector<double>> exact;
  for (const auto& s : r.solutions) {
    if (s.singular || s.rmse > 1e-6 * size) continue;
    exact.push_back(s.parameters);
    int matches = 0;
    for (const auto& t : triple) matches += synth::samePivots(synth::fixedPivots(m, s.parameters), t, 1e-4 * size);
    CHECK(matches == 1);
  }
  const synth::ExactSolutions n = synth::countExactSolutions(m, exact, 0.01 * size);
  MESSAGE(n.found << " exact mechanisms found, " << n.with_cognates << " with their cognates, " << r.simulator_calls
                  << " simulator calls");
  CHECK(n.found >= 2);
  CHECK(n.with_cognates == 3);
}

// Why a crank-rocker's path has one exact answer in this family: of its two
// cognates the left is driven by its coupler (a rocker of the original's
// turns it), and the right, written in the model's own form (crank pivot
// O3, rocker pivot O2, started along its ground link), traces the curve on
// the other circuit. The right cognate in fourbar9's form, simulated a
// phase later by both circuit files: fourbar9_circuit2 retraces the
// original's points to 1e-7 of the size, fourbar9 does not, on every set.
TEST_CASE("the right cognate in the nine-variable form lies on the other circuit") {
  const multibody::Model one = multibody::loadLinkage(kDir + "classical/fourbar9.linkage");
  const multibody::Model two = multibody::loadLinkage(kDir + "classical/fourbar9_circuit2.linkage");
  int other = 0;
  const auto sets = randomSets(one, 40, 3);
  for (const auto& p : sets) {
    const multibody::SimulationResult orig = multibody::Simulator(one, {}).run(p);
    const Foci F = foci(p);
    const Cx z = Cx(p[4], p[5]) / p[2], A = F.O1 + std::polar(p[1], p[6]), D(orig.points(0, 0), orig.points(0, 1));
    const Cx B = A + (D - A) / z;
    const Cx C3 = F.O3 + (1.0 - z) * (A - F.O1), B3 = F.O2 + (z - 1.0) * (B - A);
    // crank pivot O3, rocker pivot O2, crank pin C3, rocker pin B3, the coupler point D in C3 -> B3's frame
    const double r3 = std::abs(B3 - C3), th0 = std::arg(F.O2 - F.O3);
    const Cx local = (D - C3) / ((B3 - C3) / r3);
    const std::vector<double> q{std::abs(F.O2 - F.O3), std::abs(C3 - F.O3), r3, std::abs(B3 - F.O2), local.real(),
                                local.imag(), th0 < 0 ? th0 + 2 * M_PI : th0, F.O3.real(), F.O3.imag()};
    // its crank starts th0 and turns with the original's: at t + phase it is where the original's is at t
    double phase = (std::arg(C3 - F.O3) - q[6]) / (2 * M_PI);
    phase -= std::floor(phase);
    // 36 instants of the original and the cognate's a phase later; a run's points at unsorted
    // instants (it starts at the cycle's start, t = 0)
    std::vector<double> to, tc;
    for (int k = 0; k < 36; ++k) to.push_back((k + 0.5) / 36.0), tc.push_back(std::fmod(to.back() + phase, 1.0));
    auto run = [](const multibody::Model& m, const std::vector<double>& x, std::vector<double> times) {
      std::vector<size_t> order(times.size());
      for (size_t k = 0; k < order.size(); ++k) order[k] = k;
      std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return times[a] < times[b]; });
      multibody::SimulatorOptions so;
      so.times = {0.0};
      for (size_t k : order) so.times.push_back(times[k]);
      const auto r = multibody::Simulator(m, so).run(x);
      Eigen::MatrixXd at = Eigen::MatrixXd::Constant(static_cast<Eigen::Index>(times.size()), 2, std::nan(""));
      if (!r.summary.ok()) return at;
      for (size_t k = 0; k < order.size(); ++k) at.row(static_cast<Eigen::Index>(order[k])) = r.points.row(static_cast<Eigen::Index>(k + 1)).leftCols(2);
      return at;
    };
    const Eigen::MatrixXd original = run(one, p, to);
    const Eigen::MatrixXd centred = original.rowwise() - original.colwise().mean();
    const double size = std::sqrt(centred.rowwise().squaredNorm().mean());
    auto retraces = [&](const multibody::Model& m) {
      const Eigen::MatrixXd c = run(m, q, tc);
      return !c.hasNaN() && (c - original).rowwise().norm().maxCoeff() <= 1e-7 * size;
    };
    CHECK_FALSE(retraces(one));
    const bool onTwo = retraces(two);
    CHECK(onTwo);
    other += onTwo;
  }
  CHECK(other == 40);
}
