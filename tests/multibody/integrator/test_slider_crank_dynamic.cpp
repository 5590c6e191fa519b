// The free slider-crank of examples/slider_crank_dynamic.linkage: a
// spring-damper, a constant force, gravity and an initial crank rate, every
// physical value a parameter. Its work-energy balance (what the damper
// dissipates counted) within 1e-6 of the largest kinetic energy, and the
// sensitivities to each of its eight parameters against central differences
// of whole runs (Richardson-extrapolated), 1e-6 relative at IDAS rtol 1e-12; also at random parameter
// sets, so that no check rests on one point.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "mechsynth/multibody/analysis/energy.hpp"
#include "mechsynth/multibody/format/linkage_format.hpp"
#include "mechsynth/multibody/integrator/simulator.hpp"

using namespace mechsynth::multibody;

namespace {

Model example() { return loadLinkage(MECHSYNTH_SOURCE_DIR "/examples/slider_crank_dynamic.linkage"); }

/// A parameter set drawn inside the ranges (seeded).
std::vector<double> draw(const Model& m, std::mt19937_64& rng) {
  std::vector<double> p;
  for (const auto& q : m.parameters()) p.push_back(std::uniform_real_distribution<double>(q.lower, q.upper)(rng));
  return p;
}

}  // namespace

TEST_CASE("dynamic slider-crank: work-energy balance with spring, damper, force and gravity") {
  const Model m = example();
  REQUIRE(m.analysis() == Analysis::Dynamic);
  REQUIRE(m.dof() == 1);
  SimulatorOptions o;
  o.rtol = 1e-10;
  Simulator sim(m, o);
  std::mt19937_64 rng(3);
  for (int set = 0; set < 4; ++set) {
    const std::vector<double> p = set == 0 ? m.nominal() : draw(m, rng);
    CAPTURE(set);
    const SimulationResult r = sim.run(p);
    REQUIRE_MESSAGE(r.summary.ok(), r.summary.briefReport());
    const EnergyBalance e = energyBalance(m, p, r);
    MESSAGE("set " << set << ": drift / max kinetic = " << e.relative() << ", dissipated / max kinetic = "
                   << e.dissipated / e.max_kinetic);
    CHECK(e.relative() < 1e-6);
    if (p[1] > 0.1) CHECK(e.dissipated / e.max_kinetic > 1e-3);  // the damper does take energy out
  }
}

TEST_CASE("dynamic slider-crank: sensitivities to every physical parameter against central differences") {
  const Model m = example();
  SimulatorOptions o;
  o.rtol = 1e-12;
  o.sensitivities = true;
  for (int k = 0; k <= 100; ++k) o.times.push_back(0.005 * k);
  Simulator sim(m, o);
  o.sensitivities = false;
  Simulator plain(m, o);
  std::mt19937_64 rng(7);
  for (int set = 0; set < 2; ++set) {
    const std::vector<double> p = set == 0 ? m.nominal() : draw(m, rng);
    const SimulationResult r = sim.run(p);
    REQUIRE_MESSAGE(r.summary.ok(), r.summary.briefReport());
    for (int k = 0; k < m.np(); ++k) {
      const auto& q = m.parameters()[static_cast<size_t>(k)];
      // Richardson's extrapolation of central differences at h and 2h: its
      // truncation error is O(h^4), so h can be large enough that the
      // runs' own error (rtol / h) stays far below the sensitivity.
      const double h = 3e-3 * std::max(q.upper - q.lower, std::abs(p[static_cast<size_t>(k)]));
      auto central = [&](double step) {
        std::vector<double> pp = p, pm = p;
        pp[static_cast<size_t>(k)] += step;
        pm[static_cast<size_t>(k)] -= step;
        const SimulationResult rp = plain.run(pp), rm = plain.run(pm);
        REQUIRE(rp.summary.ok());
        REQUIRE(rm.summary.ok());
        return Eigen::MatrixXd((rp.points - rm.points) / (2 * step));
      };
      const Eigen::MatrixXd fd = (4 * central(h) - central(2 * h)) / 3;
      const Eigen::MatrixXd& s = r.dpoints[static_cast<size_t>(k)];
      const double scale = s.cwiseAbs().maxCoeff();
      const double err = (fd - s).cwiseAbs().maxCoeff();
      CAPTURE(set);
      CAPTURE(q.name);
      MESSAGE("set " << set << ", d/d" << q.name << ": max |sens - fd| = " << err << " of " << scale);
      CHECK(scale > 0.0);
      CHECK(err / scale < 1e-6);
    }
  }
}
