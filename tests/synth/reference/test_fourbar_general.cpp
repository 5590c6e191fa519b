// The general four-bar (examples/fourbar_general.linkage: the crank pin in
// polar form, the coupler point anywhere in the coupler's frame) through
// IDAS against the paper's closed form: with A0 = polar(r2, th2) the
// closed form gives the midpoint M of AB, so B = 2 M - A and the coupler
// point follows in closed form; on 40 random sets that complete the motion,
// within 1e-6 mm; its sensitivities against central differences of runs.
#include <doctest/doctest.h>

#include <cmath>
#include <random>

#include "mechsynth/multibody/analysis/derivative_check.hpp"
#include "mechsynth/multibody/format/linkage_format.hpp"
#include "mechsynth/multibody/integrator/simulator.hpp"
#include "mechsynth/synth/reference/fourbar_closed_form.hpp"

using namespace mechsynth;
using namespace mechsynth::multibody;

namespace {

const std::string kGeneral = std::string(MECHSYNTH_SOURCE_DIR) + "/examples/fourbar_general.linkage";

// Random sets of the file's box (r2 th2 xB yB xO2 yO2 ex ey) whose closed form completes the motion.
std::vector<std::vector<double>> validSets(const Model& m, const synth::FourBarClosedForm& cf, std::mt19937_64& rng, int n) {
  std::vector<std::vector<double>> sets;
  std::uniform_real_distribution<double> u(0.0, 1.0);
  while (static_cast<int>(sets.size()) < n) {
    std::vector<double> p;
    for (const auto& q : m.parameters()) p.push_back(q.lower + u(rng) * (q.upper - q.lower));
    const double th = p[1] * M_PI / 180.0;
    if (!cf.singular({p[0] * std::cos(th), p[0] * std::sin(th), p[2], p[3], p[4], p[5]})) sets.push_back(p);
  }
  return sets;
}

}  // namespace

TEST_CASE("general four-bar: the coupler point anywhere matches the closed form on 40 random sets") {
  const Model m = loadLinkage(kGeneral);
  REQUIRE(m.np() == 8);
  const synth::FourBarClosedForm cf;
  std::mt19937_64 rng(2026);
  Simulator sim(m, {});
  double worst = 0.0;
  for (const auto& p : validSets(m, cf, rng, 40)) {
    const double th = p[1] * M_PI / 180.0;
    const std::array<double, 6> paper{p[0] * std::cos(th), p[0] * std::sin(th), p[2], p[3], p[4], p[5]};
    Eigen::MatrixXd M;
    REQUIRE(cf.trajectory(paper, M));
    const SimulationResult r = sim.run(p);
    REQUIRE_MESSAGE(r.summary.ok(), r.summary.briefReport());
    REQUIRE(r.points.rows() == M.rows());
    for (Eigen::Index k = 0; k < M.rows(); ++k) {
      const double a = cf.times()[static_cast<size_t>(k)] * M_PI / 6.0;
      const Eigen::Vector2d A(paper[0] * std::cos(a) - paper[1] * std::sin(a), paper[0] * std::sin(a) + paper[1] * std::cos(a));
      const Eigen::Vector2d B = 2.0 * M.row(k).transpose() - A, d = B - A;
      const Eigen::Vector2d E = A + (p[6] * d + p[7] * Eigen::Vector2d(-d.y(), d.x())) / d.norm();
      worst = std::max(worst, (r.points.row(k).head<2>().transpose() - E).cwiseAbs().maxCoeff());
    }
  }
  MESSAGE("max |E - E_cf| = " << worst << " mm");
  CHECK(worst < 1e-6);
}

TEST_CASE("general four-bar: sensitivities to all 8 parameters agree with central differences of runs") {
  const Model m = loadLinkage(kGeneral);
  const synth::FourBarClosedForm cf;
  std::mt19937_64 rng(31);
  for (const auto& p : validSets(m, cf, rng, 4)) {
    const DerivativeCheck d = checkDerivatives(m, p);
    INFO(d.report());
    CHECK(d.ok());
    CHECK(d.worstRelativeError() < 1e-6);
  }
}
