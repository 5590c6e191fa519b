// The Roberts-Chebyshev cognates (cognates.hpp): on 200 random four-bars of
// each circuit of the nine-variable four-bar that complete the cycle, and on
// random sets of the paper's four-bar, both cognates, simulated from their
// linkage text, trace the original's timed trajectory within 1e-9 of its
// size; their pivots form the triangle similar to the coupler's (closed
// form); the right one is a four-bar driven from a fixed pivot; a model
// without cognates is refused saying why.
#include <doctest/doctest.h>

#include <cmath>
#include <complex>
#include <random>

#include "mechsynth/multibody/format/linkage_format.hpp"
#include "../../multibody/format/malformed_linkages.hpp"
#include "mechsynth/multibody/integrator/simulator.hpp"
#include "mechsynth/multibody/model/geometry.hpp"
#include "mechsynth/synth/comparison/comparison.hpp"
#include "mechsynth/synth/synthesis/cognates.hpp"
#include "mechsynth/synth/synthesis/path_defects.hpp"

using namespace mechsynth;

namespace {

const std::string kDir = std::string(MECHSYNTH_SOURCE_DIR) + "/examples/";

// Random parameter sets of m in its box whose motion completes the span.
std::vector<std::vector<double>> completing(const multibody::Model& m, int n, uint64_t seed) {
  std::mt19937_64 rng(seed);
  multibody::Simulator sim(m, multibody::SimulatorOptions::outputsOnly());
  std::vector<std::vector<double>> sets;
  while (static_cast<int>(sets.size()) < n) {
    std::vector<double> p;
    for (const auto& q : m.parameters()) p.push_back(std::uniform_real_distribution<double>(q.lower, q.upper)(rng));
    if (sim.run(p).summary.ok()) sets.push_back(p);
  }
  return sets;
}

// The point's world position at t0.
std::complex<double> at(const multibody::Model& m, const std::string& point, std::span<const double> p) {
  const auto& e = m.points()[m.findPoint(point)->u()].p0;
  return {e.x.eval<double>(p), e.y.eval<double>(p)};
}

// The largest distance between the two runs' output points, over all samples (both must complete).
double deviation(const multibody::Model& a, const multibody::Model& b, std::span<const double> p) {
  multibody::SimulatorOptions o = multibody::SimulatorOptions::outputsOnly();
  o.rtol = 1e-12;
  const auto ra = multibody::Simulator(a, o).run(p), rb = multibody::Simulator(b, o).run(p);
  REQUIRE(ra.summary.ok());
  REQUIRE(rb.summary.ok());
  return (ra.points.leftCols(2) - rb.points.leftCols(2)).rowwise().norm().maxCoeff();
}

double size(const multibody::Model& m, std::span<const double> p) {
  const Eigen::MatrixXd c = multibody::Simulator(m, {}).run(p).points.leftCols(2);
  return std::sqrt((c.rowwise() - c.colwise().mean()).rowwise().squaredNorm().mean());
}

void checkCognates(const multibody::Model& m, std::span<const double> p, const char* O1, const char* O2,
                   const char* A, const char* B, const char* D) {
  const auto cognates = synth::fourBarCognates(m, p);
  REQUIRE(cognates.size() == 2);
  CHECK(cognates[0].name == "left");
  CHECK(cognates[1].name == "right");
  CHECK(cognates[1].timed);
  const double L = size(m, p);
  const std::complex<double> z = (at(m, D, p) - at(m, A, p)) / (at(m, B, p) - at(m, A, p));
  const std::complex<double> o3 = at(m, O1, p) + z * (at(m, O2, p) - at(m, O1, p));
  for (const auto& c : cognates) {
    // the file is the cognate: read back, it traces the original's trajectory
    const multibody::Model read = multibody::parseLinkage(c.text, "cognate_" + c.name + ".linkage");
    CHECK(deviation(m, read, p) <= 1e-9 * L);
    // its pivots: one of the original's and the third, O3
    const auto& joints = read.joints();
    std::vector<std::complex<double>> pivots;
    for (const auto& j : joints)
      if (j.i.value == 0 || j.j.value == 0) pivots.push_back(at(read, read.points()[j.at.u()].name, p));
    REQUIRE(pivots.size() == 2);
    const std::complex<double> kept = at(m, c.name == "left" ? O1 : O2, p);
    CHECK(std::min(std::abs(pivots[0] - kept), std::abs(pivots[1] - kept)) <= 1e-9 * L);
    CHECK(std::min(std::abs(pivots[0] - o3), std::abs(pivots[1] - o3)) <= 1e-9 * L);
  }
  // the right cognate is a four-bar driven at a fixed pivot, its crank (1 - z) times the original's
  const auto shape = synth::fourBarShape(cognates[1].model);
  REQUIRE(shape);
  const auto links = synth::fourBarLinks(cognates[1].model, *shape, p);
  const auto original = synth::fourBarLinks(m, *synth::fourBarShape(m), p);
  CHECK(links.crank == doctest::Approx(std::abs(1.0 - z) * original.crank).epsilon(1e-12));
  CHECK(links.rocker == doctest::Approx(std::abs(z - 1.0) * original.coupler).epsilon(1e-12));
}

}  // namespace

TEST_CASE("cognates of 200 random nine-variable four-bars of each circuit trace the original's trajectory") {
  for (const char* file : {"classical/fourbar9.linkage", "classical/fourbar9_circuit2.linkage"}) {
    CAPTURE(file);
    const multibody::Model m = multibody::loadLinkage(kDir + file);
    const auto sets = completing(m, 200, 31);
    for (size_t k = 0; k < sets.size(); ++k) {
      CAPTURE(k);
      checkCognates(m, sets[k], "O1", "O2", "A", "B", "C");
    }
  }
}

TEST_CASE("cognates of the paper's four-bar trace its trajectory, at other parameters from the same files") {
  const multibody::Model m = multibody::loadLinkage(kDir + "fourbar_paper.linkage");
  const auto sets = completing(m, 40, 32);
  for (size_t k = 0; k < sets.size(); ++k) {
    CAPTURE(k);
    checkCognates(m, sets[k], "O1", "O2", "A", "B", "E");
  }
  // a cognate's file holds the original's parameters: at another set it is that set's cognate
  const auto cognates = synth::fourBarCognates(m, sets[0]);
  for (const auto& c : cognates) CHECK(deviation(m, c.model, sets[1]) <= 1e-9 * size(m, sets[1]));
}

TEST_CASE("a model without cognates is refused saying why") {
  // the parser tests' four-bar with a coupler point and no output yet
  std::string fourbar = testing::kFourBar;
  fourbar.replace(fourbar.find("body coupler A B\n"), 17, "point E = (A + B) / 2\nbody coupler A B E\n");
  fourbar.erase(fourbar.find("output B\n"));
  const auto refused = [](const std::string& text, const std::string& why) {
    const multibody::Model m = multibody::parseLinkage(text);
    try {
      synth::fourBarCognates(m, m.nominal());
      FAIL("no error");
    } catch (const std::invalid_argument& e) {
      CHECK(std::string(e.what()).find(why) != std::string::npos);
    }
  };
  refused(fourbar + "output A\n", "is a joint of the coupler");
  const multibody::Model sixbar = multibody::loadLinkage(kDir + "watt_sixbar.linkage");
  CHECK_THROWS_WITH_AS(synth::fourBarCognates(sixbar, sixbar.nominal()), doctest::Contains("four-bar"),
                       std::invalid_argument);
  // a crank's point: the model is a four-bar, the point is not on its coupler
  std::string crankPoint = fourbar;
  crankPoint.replace(crankPoint.find("body crank O1 A"), 15, "point K = (30, 60)\nbody crank O1 A K");
  refused(crankPoint + "output K\n", "on the coupler");
  // the coupler point's cognates exist: this one is accepted
  const multibody::Model ok = multibody::parseLinkage(fourbar + "output E\n");
  CHECK(synth::fourBarCognates(ok, ok.nominal()).size() == 2);
}

TEST_CASE("the timed cognate within the model's family: found where the family holds it, and compare's parameter error is the smaller") {
  // every joint and the coupler point's offsets free: the family holds its timed cognates
  const multibody::Model general = multibody::parseLinkage(R"(units length mm  angle deg  time s
param xO1 = 0 in [-400, 400]
param yO1 = 0 in [-400, 400]
param xA = 30 in [-400, 400]
param yA = 60 in [-400, 400]
param xB = 200 in [-400, 400]
param yB = 120 in [-400, 400]
param xO2 = 160 in [-400, 400]
param yO2 = 10 in [-400, 400]
param u = 0.4 in [-3, 3]
param v = 0.3 in [-3, 3]
point O1 = (xO1, yO1)
point O2 = (xO2, yO2)
point A = (xA, yA)
point B = (xB, yB)
point D = A + u * (B - A) + v * (A.y - B.y, B.x - A.x)
body crank O1 A
body coupler A B D
body rocker O2 B
revolute O1 ground crank
revolute A crank coupler
revolute B coupler rocker
revolute O2 rocker ground
drive crank angle = 120 * t
simulate t = 0 .. 1  samples 200
output D
)", "general.linkage");
  std::mt19937_64 rng(33);
  multibody::Simulator sim(general, multibody::SimulatorOptions::outputsOnly());
  int found = 0, tried = 0;
  while (tried < 30) {
    std::vector<double> p{0, 0};
    for (int k = 2; k < 8; ++k) p.push_back(std::uniform_real_distribution<double>(-150, 150)(rng));
    p.push_back(std::uniform_real_distribution<double>(-1, 1)(rng)), p.push_back(std::uniform_real_distribution<double>(-1, 1)(rng));
    if (!sim.run(p).summary.ok()) continue;
    ++tried;
    const auto twin = synth::timedCognateInFamily(general, p);
    if (!twin) continue;
    ++found;
    // the family at the twin's parameters traces the same timed trajectory
    multibody::SimulatorOptions o = multibody::SimulatorOptions::outputsOnly();
    o.rtol = 1e-12;
    const auto a = multibody::Simulator(general, o).run(p), b = multibody::Simulator(general, o).run(*twin);
    REQUIRE(b.summary.ok());
    CHECK((a.points.leftCols(2) - b.points.leftCols(2)).rowwise().norm().maxCoeff() <= 1e-9 * size(general, p));
    // compare's parameter error: an estimate at the twin is no error
    synth::CaseResult c;
    c.truth = p, c.twin = twin;
    synth::SynthesisResult r;
    r.parameters = *twin;
    c.result.push_back(r);
    CHECK(synth::summarise({c}, 0, "twin").param_error_median == 0.0);
  }
  CHECK(found >= 20);  // the twin's offsets z / (z - 1) leave [-3, 3] now and then
  // the paper's four-bar holds none: its crank's pivot is fixed at the origin
  const multibody::Model paper = multibody::loadLinkage(kDir + "fourbar_paper.linkage");
  CHECK_FALSE(synth::timedCognateInFamily(paper, paper.nominal()));
}
