// Dynamic analysis through singular configurations (the damped form of
// multibody/dae/equations.hpp) against an independent reference: the IFToMM
// A02 N-four-bar, whose motion stays on the parallelogram branch, so that one
// coordinate describes it exactly; its sensitivities through the passages;
// and a motion that cannot pass, which still stops.
#include <doctest/doctest.h>

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "mechsynth/multibody/analysis/energy.hpp"
#include "mechsynth/multibody/format/linkage_format.hpp"
#include "mechsynth/multibody/integrator/simulator.hpp"

using namespace mechsynth::multibody;

namespace {

// N parallelograms of rockers L long (mass 1, inertia L^2/12) and couplers 1
// long (mass mc, inertia mc/12), gravity down, rocker 0 turning at -1 rad/s.
std::string nFourBar(int n, double t1, int samples) {
  std::string s = "units length m  angle rad  time s  mass kg\nparam L = 1 in [0.5, 2]\nparam mc = 1 in [0.5, 2]\n";
  for (int i = 0; i <= n; ++i) {
    const std::string k = std::to_string(i);
    s += "point O" + k + " = (" + k + ", 0)\npoint B" + k + " = (" + k + ", L)\n";
    s += "body rocker" + k + " O" + k + " B" + k + " mass 1 inertia L*L/12\n";
    s += "revolute O" + k + " ground rocker" + k + "\n";
  }
  for (int i = 0; i < n; ++i) {
    const std::string k = std::to_string(i), k1 = std::to_string(i + 1);
    s += "body coupler" + k + " B" + k + " B" + k1 + " mass mc inertia mc/12\n";
    s += "revolute B" + k + " rocker" + k + " coupler" + k + "\nrevolute B" + k1 + " coupler" + k + " rocker" + k1 + "\n";
  }
  s += "gravity (0, -9.81)\ninitial rocker0 rate = -1\n";
  s += "simulate t = 0 .. " + std::to_string(t1) + "  samples " + std::to_string(samples) + "\noutput B0\n";
  return s;
}

// The same motion in its one coordinate, the rockers' angle from the
// vertical: I th'' = g c sin th with I = (n+1) L^2/3 + n mc L^2 and
// c = (n+1) L/2 + n mc L, th(0) = 0, th'(0) = 1; B0 x = L sin th. Classical
// Runge-Kutta at 2e-6 s (its error near 1e-14 m over 10 s).
std::vector<double> referenceX(int n, double L, double mc, const Eigen::VectorXd& times) {
  const double inertia = (n + 1) * L * L / 3 + n * mc * L * L, c = (n + 1) * L / 2 + n * mc * L;
  const double k = 9.81 * c / inertia;
  double th = 0.0, w = 1.0, t = 0.0;
  std::vector<double> x;
  for (Eigen::Index i = 0; i < times.size(); ++i) {
    while (t < times(i) - 1e-12) {
      const double h = std::min(2e-6, times(i) - t);
      const double a1 = w, b1 = k * std::sin(th);
      const double a2 = w + h / 2 * b1, b2 = k * std::sin(th + h / 2 * a1);
      const double a3 = w + h / 2 * b2, b3 = k * std::sin(th + h / 2 * a2);
      const double a4 = w + h * b3, b4 = k * std::sin(th + h * a3);
      th += h / 6 * (a1 + 2 * a2 + 2 * a3 + a4);
      w += h / 6 * (b1 + 2 * b2 + 2 * b3 + b4);
      t += h;
    }
    x.push_back(L * std::sin(th));
  }
  return x;
}

double worstDifference(const std::vector<double>& a, const Eigen::VectorXd& b) {
  double worst = 0.0;
  for (size_t i = 0; i < a.size(); ++i) worst = std::max(worst, std::abs(a[i] - b(static_cast<Eigen::Index>(i))));
  return worst;
}

}  // namespace

TEST_CASE("A02 N-four-bar, N = 2 and 40, over 10 s: B0 within 2e-4 m of the one-coordinate motion, energy kept") {
  // Measured: B0 within 6.8e-5 m (N = 2, 8 passages) and 7.9e-5 m (N = 40,
  // 10 passages); energy within 5.2e-8 and 1.5e-7 of the largest kinetic energy.
  for (int n : {2, 40}) {
    CAPTURE(n);
    const Model m = parseLinkage(nFourBar(n, 10.0, 1001));
    Simulator sim(m);
    const SimulationResult r = sim.run(m.nominal());
    REQUIRE(r.summary.ok());
    CHECK(r.t(r.t.size() - 1) == doctest::Approx(10.0));
    CHECK(r.summary.singularPassages() >= 8);  // the bars lie flat twice a turn
    // each passage names the N rows that become dependent there (N ranks lost)
    for (const auto& p : r.summary.passages) {
      CHECK(p.rows.size() == static_cast<size_t>(n));
      CHECK(p.t_leave > p.t_enter);
      CHECK(p.smallest < 0.1);  // below 1e-3, or below 0.1 where the GGL corrector failed first
    }
    CHECK(worstDifference(referenceX(n, 1.0, 1.0, r.t), r.points.col(0)) < 2e-4);
    const EnergyBalance e = energyBalance(m, m.nominal(), r);
    CHECK(e.relative() < 1e-6);
  }
}

TEST_CASE("the file's A02 examples run through: N = 2 passes 8 singular configurations, B0 on the reference") {
  const Model m = loadLinkage(std::string(MECHSYNTH_SOURCE_DIR) + "/examples/nfourbar_2.linkage");
  Simulator sim(m);
  const SimulationResult r = sim.run(m.nominal());
  REQUIRE(r.summary.ok());
  CHECK(r.summary.singularPassages() == 8);
  CHECK(worstDifference(referenceX(2, 1.0, 1.0, r.t), r.points.col(0)) < 2e-4);
}

TEST_CASE("through singular passages the sensitivities follow the one-coordinate motion's derivatives") {
  // Over 3 s (two passages), dB0x/dL and dB0x/dmc against central differences
  // of the reference (h = 1e-6, exact to about 1e-8): measured within 1.1e-4
  // and 1.0e-4 of each one's largest; before the first passage within 1e-7.
  const Model m = parseLinkage(nFourBar(2, 3.0, 301));
  SimulatorOptions o;
  o.sensitivities = true;
  Simulator sim(m, o);
  const std::vector<double> p = m.nominal();
  const SimulationResult r = sim.run(p);
  REQUIRE(r.summary.ok());
  REQUIRE(r.summary.singularPassages() >= 1);
  for (int k = 0; k < 2; ++k) {
    CAPTURE(k);
    const double h = 1e-6;
    std::vector<double> pa = p, pb = p;
    pa[static_cast<size_t>(k)] += h;
    pb[static_cast<size_t>(k)] -= h;
    const std::vector<double> a = referenceX(2, pa[0], pa[1], r.t), b = referenceX(2, pb[0], pb[1], r.t);
    double worst = 0.0, scale = 0.0, worst_before = 0.0;
    for (Eigen::Index i = 0; i < r.t.size(); ++i) {
      const double want = (a[static_cast<size_t>(i)] - b[static_cast<size_t>(i)]) / (2 * h);
      const double e = std::abs(r.dpoints[static_cast<size_t>(k)](i, 0) - want);
      scale = std::max(scale, std::abs(want));
      worst = std::max(worst, e);
      if (r.t(i) < 0.6) worst_before = std::max(worst_before, e);
    }
    CHECK(worst < 5e-4 * scale);
    CHECK(worst_before < 1e-6 * scale);
  }
}

TEST_CASE("a dynamic slider pushed past its dead centre stops there as singular, with the time and the cause") {
  // The slider is driven outward at 0.5 m/s from 3.372 m: crank (1 m) and rod
  // (3 m) align at 4 m, at t = 1.256 s; beyond it no configuration exists. A
  // pendulum on the rod leaves a degree of freedom: dynamic analysis.
  const Model m = parseLinkage(R"(units length m  angle deg  time s  mass kg
point O = (0, 0)
point A = (cos(60), sin(60))
point B = (cos(60) + sqrt(9 - sin(60) * sin(60)), 0)
point C = (A + B) / 2
point D = C + (0, -0.5)
point E = B + (0.1, 0)
body crank O A mass 1 inertia 0.1
body rod A B C mass 1 inertia 0.5
body slider B E mass 1 inertia 0.01
body bob C D mass 0.5 inertia 0.01
revolute O ground crank
revolute A crank rod
revolute B rod slider
revolute C rod bob
prismatic B ground slider angle 0
drive prismatic B distance = 0.5 * t
gravity (0, -9.81)
simulate t = 0 .. 2  samples 201
output D
)");
  REQUIRE(m.analysis() == Analysis::Dynamic);
  Simulator sim(m);
  const SimulationResult r = sim.run(m.nominal());
  const double t_dead = (4.0 - (0.5 + std::sqrt(9.0 - 0.75))) / 0.5;
  CAPTURE(r.summary.cause);
  CHECK(r.summary.termination() == Termination::Singular);
  CHECK(r.summary.t_end == doctest::Approx(t_dead).epsilon(0.02));
  CHECK(!r.summary.cause.empty());
}

namespace {
// The largest distance of the third crank's pin from its 60 mm circle.
double pinOffCircle(const SimulationResult& r) {
  double worst = 0.0;
  for (Eigen::Index i = 0; i < r.t.size(); ++i)
    worst = std::max(worst, std::abs(std::hypot(r.points(i, 0) - 600.0, r.points(i, 1)) - 60.0));
  return worst;
}
}  // namespace

TEST_CASE("the coupling rod on three wheels: one redundant row left out, the third pin on its circle") {
  // Measured: 5.7e-14 mm driven over a turn; 7.2e-8 mm coasting 2 s under
  // gravity through 5 flat instants, where the damped form keeps every row.
  const std::string dir = std::string(MECHSYNTH_SOURCE_DIR) + "/examples/";
  for (const char* name : {"coupling_rod", "coupling_rod_dynamic"}) {
    CAPTURE(name);
    const Model m = loadLinkage(dir + name + ".linkage");
    REQUIRE(m.redundantRows().size() == 1);
    CHECK(m.constraintName(m.redundantRows()[0]) == "revolute 'A3' (y)");
    Simulator sim(m);
    const SimulationResult r = sim.run(m.nominal());
    REQUIRE(r.summary.ok());
    CHECK(pinOffCircle(r) < 1e-6);
    if (m.analysis() == Analysis::Dynamic) {
      CHECK(r.summary.singularPassages() >= 4);
      CHECK(energyBalance(m, m.nominal(), r).relative() < 1e-6);
    }
  }
}

TEST_CASE("a third crank of 61 mm where the others are 60 cannot move: the build names its joint") {
  const std::string path = std::string(MECHSYNTH_SOURCE_DIR) + "/examples/coupling_rod.linkage";
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  std::string s = text.str();
  const std::string from = "point A3 = O3 + A1";
  REQUIRE(s.find(from) != std::string::npos);
  s.replace(s.find(from), from.size(), "point A3 = O3 + A1 * 61 / 60");
  try {
    parseLinkage(s, "rod61.linkage");
    FAIL("built");
  } catch (const std::exception& e) {
    const std::string what = e.what();
    CHECK(what.find("rod61.linkage:") == 0);
    CHECK(what.find("redundant or conflicting constraints: revolute 'A3'") != std::string::npos);
  }
}

TEST_CASE("a double parallelogram's second coupler is a redundant bar: left out, and it stays level") {
  // Measured: C2 within 4.3e-14 mm of its 120 mm circle, the upper coupler
  // turned by 7.2e-13 deg over the swing.
  const Model m = loadLinkage(std::string(MECHSYNTH_SOURCE_DIR) + "/examples/double_parallelogram.linkage");
  REQUIRE(m.redundantRows().size() == 1);
  CHECK(m.constraintName(m.redundantRows()[0]) == "revolute 'C2' (x)");
  Simulator sim(m);
  const SimulationResult r = sim.run(m.nominal());
  REQUIRE(r.summary.ok());
  const int upper = 3;  // rocker1, rocker2, lower, upper
  double off = 0.0, turned = 0.0;
  for (Eigen::Index i = 0; i < r.t.size(); ++i) {
    off = std::max(off, std::abs(std::hypot(r.points(i, 0) - 200.0, r.points(i, 1)) - 120.0));
    turned = std::max(turned, std::abs(r.q(i, 3 * upper + 2) - r.q(0, 3 * upper + 2)));
  }
  CHECK(off < 1e-9);
  CHECK(turned < 1e-9);
}
