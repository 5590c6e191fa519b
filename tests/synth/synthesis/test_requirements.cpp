// A designer's requirements and several answers (synthesis.hpp,
// path_defects.hpp, minima.hpp): the closed-form extremes of the
// transmission angle over the crank's travel against the angle sampled
// from simulations (a full turn on both circuits of the nine-variable
// four-bar, a 30 deg travel of the paper's four-bar) and their derivatives
// against central differences; the distinct minima and the agreement rule;
// a D-shaped foot path searched with min-transmission=20 returns at least 3
// distinct designs at 20 deg or more, stopped by the agreement rule.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "mechsynth/multibody/format/linkage_format.hpp"
#include "mechsynth/multibody/integrator/simulator.hpp"
#include "mechsynth/synth/synthesis/minima.hpp"
#include "mechsynth/synth/synthesis/path_defects.hpp"
#include "mechsynth/synth/synthesis/synthesis.hpp"

using namespace mechsynth;

namespace {

const std::string kDir = std::string(MECHSYNTH_SOURCE_DIR) + "/examples/";

double closedFormLeast(const multibody::Model& m, std::span<const double> p) {
  const auto s = *synth::fourBarShape(m);
  const Eigen::Vector2d c = synth::transmissionCosines(m, s, p, synth::crankTravel(m, s));
  return std::acos(std::min(1.0, std::max(std::abs(c(0)), std::abs(c(1))))) * 180.0 / std::numbers::pi;
}

}  // namespace

TEST_CASE("the transmission angle's closed-form extremes match the simulated ones, and their derivatives central differences") {
  for (const char* file : {"classical/fourbar9.linkage", "classical/fourbar9_circuit2.linkage", "fourbar_paper.linkage"}) {
    CAPTURE(file);
    const multibody::Model m = multibody::loadLinkage(kDir + file);
    const auto s = *synth::fourBarShape(m);
    const auto travel = synth::crankTravel(m, s);
    std::mt19937_64 rng(77);
    multibody::Simulator sim(m, multibody::SimulatorOptions::outputsOnly());
    std::vector<int> all;
    for (int k = 0; k < m.np(); ++k) all.push_back(k);
    int checked = 0;
    while (checked < 30) {
      std::vector<double> p;
      for (const auto& q : m.parameters()) p.push_back(std::uniform_real_distribution<double>(q.lower, q.upper)(rng));
      if (!sim.run(p).summary.ok()) continue;
      ++checked;
      const double sampled = *synth::pathDefects(m, p, 0.0).min_transmission_deg;
      const double closed = closedFormLeast(m, p);
      CHECK(closed <= sampled + 1e-7);           // the sampled minimum cannot be below the true one
      CHECK(sampled - closed <= 0.2);            // and lies within the samples' spacing of it
      Eigen::MatrixXd d;
      const Eigen::Vector2d c = synth::transmissionCosines(m, s, p, travel, all, &d);
      for (int k = 0; k < m.np(); ++k) {
        const double h = 1e-6 * std::max(1.0, std::abs(p[static_cast<size_t>(k)]));
        std::vector<double> up = p, down = p;
        up[static_cast<size_t>(k)] += h, down[static_cast<size_t>(k)] -= h;
        const Eigen::Vector2d fd = (synth::transmissionCosines(m, s, up, travel) -
                                    synth::transmissionCosines(m, s, down, travel)) / (2 * h);
        CHECK(std::abs(fd(0) - d(0, k)) <= 1e-6 * (1 + std::abs(fd(0))));
        CHECK(std::abs(fd(1) - d(1, k)) <= 1e-6 * (1 + std::abs(fd(1))));
      }
      CHECK(std::abs(c(0)) <= 1.0 + 1e-12);  // it assembles over its whole travel
      CHECK(std::abs(c(1)) <= 1.0 + 1e-12);
    }
  }
}

TEST_CASE("the requirements' residual rows: their Jacobian against central differences (1e-6)") {
  const multibody::Model m = multibody::loadLinkage(kDir + "classical/fourbar9.linkage");
  synth::TargetPoints target;
  target.timed = false;
  target.x = {10, 30, 20, -5}, target.y = {5, 10, 30, 20};
  synth::TrajectoryObjective f(m, synth::DesignSpace::all(m), target);
  synth::DesignRequirements q;
  // near nominal the crank-rocker conditions hold (their rows zero) and the other two bind
  q.grashof_crank = true, q.grashof_margin = 0.7, q.min_transmission_deg = 60.0;
  f.require(q);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<int> active(5, 0);
  for (int trial = 0; trial < 12; ++trial) {
    std::vector<double> p = m.nominal();
    for (size_t k = 0; k < 6; ++k) p[k] += 2.0 * u(rng);
    const std::vector<double> x = f.withInstants(p);
    Eigen::VectorXd r, rp, rm;
    Eigen::MatrixXd J;
    if (!f.residuals(x, r, &J)) continue;
    const Eigen::Index rows = 5, first = r.size() - rows;  // crank-rocker (2), margin (1), transmission (2)
    for (Eigen::Index i = first; i < r.size(); ++i) {
      if (r(i) < 1e-6) continue;  // a requirement that holds: its row is zero, its kink at the bound
      ++active[static_cast<size_t>(i - first)];
      for (size_t k = 0; k < 9; ++k) {
        const double h = 1e-6 * (f.design().upper[k] - f.design().lower[k]);
        std::vector<double> a = x, b = x;
        a[k] += h, b[k] -= h;
        REQUIRE(f.residuals(a, rp, nullptr));
        REQUIRE(f.residuals(b, rm, nullptr));
        CAPTURE(trial);
        CAPTURE(i - first);
        CAPTURE(k);
        CHECK(std::abs(J(i, static_cast<Eigen::Index>(k)) - (rp(i) - rm(i)) / (2 * h)) <= 1e-6 * J.row(i).norm());
      }
    }
  }
  CHECK(active[2] >= 5);                   // the margin
  CHECK(active[3] + active[4] >= 5);       // the transmission angle at either extreme
}

TEST_CASE("minima: distinct designs kept apart, the best agreed by two stationary descents, one of them blind") {
  const std::vector<double> lo{0, 0}, hi{10, 10};
  synth::Minima seen(lo, hi, 2);
  seen.add({1, 1}, 2.0, true);
  CHECK_FALSE(seen.bestAgreed());
  seen.add({5, 5}, 1.0, true);  // a better design far away
  CHECK(seen.size() == 2);
  CHECK_FALSE(seen.bestAgreed());
  seen.add({5.1, 5}, 1.0 + 1e-9, false);  // the same design, not stationary: no agreement
  CHECK(seen.size() == 2);
  CHECK_FALSE(seen.bestAgreed());
  seen.add({9, 1}, 1.0 + 1e-8, true);  // another design of the same fit (a cognate): agreement
  CHECK(seen.bestAgreed());
  // descents from around one estimate share its basin: two of them alone do not agree
  synth::Minima local(lo, hi, 2);
  local.add({1, 1}, 1.0, true, false);
  local.add({1.05, 1}, 1.0, true, false);
  CHECK_FALSE(local.bestAgreed());
  local.add({1.02, 1}, 1.0, true, true);
  CHECK(local.bestAgreed());
  const auto best = seen.best(2);
  REQUIRE(best.size() == 2);
  CHECK(best[0].objective == 1.0);
  CHECK(best[0].descents == 2);
  CHECK(best[1].objective == 1.0 + 1e-8);
}

TEST_CASE("a D-shaped foot path with min-transmission=20: at least 3 distinct designs at 20 deg or more, in one round" * doctest::test_suite("slow")) {
  const multibody::Model m = multibody::loadLinkage(kDir + "classical/fourbar9.linkage");
  synth::TargetPoints t = synth::readTarget(kDir + "classical/d_foot_path.csv", &m.span());
  REQUIRE_FALSE(t.timed);
  synth::TrajectoryObjective f(m, synth::DesignSpace::all(m), t);
  synth::DesignRequirements q;
  q.min_transmission_deg = 20.0;
  f.require(q);
  synth::SolverOptions o;
  o.solutions = 5;
  const synth::SynthesisResult r = synth::synthesise(f, synth::Method::Global, o);
  CHECK(r.stop == synth::SynthesisStop::Agreed);
  REQUIRE(r.solutions.size() >= 3);
  for (const auto& s : r.solutions) {
    const synth::PathDefects d = synth::pathDefects(m, s.parameters, 0.0);
    CHECK(*d.min_transmission_deg >= 20.0);
    CHECK(d.circuit_ok);
    CHECK(s.rmse <= 1.0);  // mm, on a path of 40 x 14 mm
  }
  CHECK(r.solutions.front().rmse == doctest::Approx(r.rmse).epsilon(1e-3));  // r.rmse holds the penalty rows too
  CHECK(r.termination.find("round 1") != std::string::npos);
}

TEST_CASE("defects speak of circuits only where the joints close a loop") {
  const multibody::Model pendulum = multibody::loadLinkage(kDir + "pendulum.linkage");
  const synth::PathDefects open = synth::pathDefects(pendulum, pendulum.nominal(), 0.0);
  CHECK_FALSE(open.closed_loop);
  CHECK(open.text() == "order kept");
  const multibody::Model fourbar = multibody::loadLinkage(kDir + "fourbar_paper.linkage");
  const synth::PathDefects closed = synth::pathDefects(fourbar, fourbar.nominal(), 0.0);
  CHECK(closed.closed_loop);
  CHECK(closed.text().rfind("order kept, one circuit, ", 0) == 0);
}
