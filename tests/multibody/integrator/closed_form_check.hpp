// An example against its closed form: positions at seeded random
// parameter sets and sensitivities against central differences of the
// closed form, both at a tight tolerance.
#pragma once

#include <doctest/doctest.h>

#include <algorithm>
#include <functional>
#include <random>
#include <vector>

#include <Eigen/Core>

#include "mechsynth/multibody/integrator/simulator.hpp"

namespace mechsynth::testing {

/// The output points of `m` at parameters p, by a closed form: (samples x 2 outputs).
using ClosedForm = std::function<Eigen::MatrixXd(const std::vector<double>& p, const Eigen::VectorXd& t)>;

/// Runs the example at the nominal parameters and at `sets` seeded random
/// sets in its ranges; the outputs against the closed form (1e-6 mm) and
/// their sensitivities against central differences of the closed form (1e-6
/// of the largest). Returns the worst position error.
inline double checkAgainstClosedForm(const multibody::Model& m, const ClosedForm& f, int sets, std::uint64_t seed) {
  multibody::SimulatorOptions o;
  o.sensitivities = true;
  o.rtol = 1e-10;
  multibody::Simulator sim(m, o);
  std::mt19937_64 rng(seed);
  double worst = 0.0;
  for (int set = 0; set <= sets; ++set) {
    std::vector<double> p = m.nominal();
    if (set > 0)
      for (size_t k = 0; k < p.size(); ++k)
        p[k] = std::uniform_real_distribution<double>(m.parameters()[k].lower, m.parameters()[k].upper)(rng);
    CAPTURE(set);
    const auto res = sim.run(p);
    REQUIRE_MESSAGE(res.summary.ok(), res.summary.briefReport());
    const double pos = (res.points - f(p, res.t)).cwiseAbs().maxCoeff();
    CHECK(pos < 1e-6);
    worst = std::max(worst, pos);
    double largest = 0.0, worst_sens = 0.0;
    for (size_t k = 0; k < p.size(); ++k) {
      const double h = 1e-5 * (m.parameters()[k].upper - m.parameters()[k].lower);
      std::vector<double> pp = p, pm = p;
      pp[k] += h;
      pm[k] -= h;
      const Eigen::MatrixXd fd = (f(pp, res.t) - f(pm, res.t)) / (2 * h);
      largest = std::max(largest, fd.cwiseAbs().maxCoeff());
      worst_sens = std::max(worst_sens, (res.dpoints[k] - fd).cwiseAbs().maxCoeff());
    }
    CHECK(worst_sens < 1e-6 * largest);
  }
  return worst;
}

}  // namespace mechsynth::testing
