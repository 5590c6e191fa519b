// Bodies the drivers prescribe outright move in closed form (prescribed.hpp):
// the integration of the others must give what integrating every body gives,
// for the bodies, the output points and all their sensitivities.
#include <doctest/doctest.h>

#include "mechsynth/multibody/format/linkage_format.hpp"
#include "mechsynth/multibody/dae/prescribed.hpp"
#include "mechsynth/multibody/integrator/simulator.hpp"

using namespace mechsynth::multibody;

namespace {

// A two-link arm (shoulder driven absolutely, elbow driven relative to the
// upper arm, so both links are prescribed) whose hand drives a dyad to ground.
// Outputs on the prescribed forearm and on the free dyad.
constexpr const char* kArm = R"(
units length mm  angle deg  time s
param L1 = 40 in [30, 50]
param L2 = 25 in [20, 30]
param xQ = 90 in [80, 100]
point O = (0, 0)
point A = polar(L1, 30)
point H = A + polar(L2, 80)
point Q = (xQ, 10)
point C = intersect(H, 60, Q, 55, -1)
point T = A + polar(L2 / 2, 80) + polar(5, 170)
body upper O A
body fore A H T
body link H C
body rocker Q C
revolute O ground upper
revolute A upper fore
revolute H fore link
revolute C link rocker
revolute Q ground rocker
drive upper angle = 20 * t
drive revolute A angle = -15 * t
simulate t = 0 .. 1  samples 101
output T C
)";

double maxDiff(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  REQUIRE(a.rows() == b.rows());
  REQUIRE(a.cols() == b.cols());
  return (a - b).cwiseAbs().maxCoeff();
}

// Every recorded quantity of the run with elimination against the run without.
void checkEquivalent(const Model& model, double tol, double bound) {
  SimulatorOptions opt;
  opt.rtol = tol;
  opt.sensitivities = model.np() > 0;
  const SimulationResult reduced = Simulator(model, opt).run(model.nominal());
  opt.eliminate_prescribed = false;
  const SimulationResult full = Simulator(model, opt).run(model.nominal());
  REQUIRE_MESSAGE(reduced.summary.ok(), reduced.summary.briefReport());
  REQUIRE_MESSAGE(full.summary.ok(), full.summary.briefReport());
  const double worst = std::max(maxDiff(reduced.points, full.points), maxDiff(reduced.q, full.q));
  const double worstV = maxDiff(reduced.v, full.v), scaleV = full.v.cwiseAbs().maxCoeff();
  double worstSens = 0.0, scale = 0.0;
  for (size_t k = 0; k < full.dq.size(); ++k) {
    worstSens = std::max({worstSens, maxDiff(reduced.dq[k], full.dq[k]), maxDiff(reduced.dpoints[k], full.dpoints[k])});
    scale = std::max(scale, full.dq[k].cwiseAbs().maxCoeff());
  }
  MESSAGE((model.bodies().size() - 1) << " bodies, " << reduced.summary.steps << " / " << full.summary.steps
                                      << " steps: max |difference| " << worst << " (q, points), " << worstV
                                      << " of max |v| " << scaleV << ", " << worstSens << " of max |dq/dp| "
                                      << scale);
  CHECK(worst < bound);
  CHECK(worstV < bound * scaleV);
  CHECK(worstSens < bound * std::max(1.0, scale));
}

}  // namespace

TEST_CASE("prescribed bodies: the driven crank of a four-bar, and a chain of two driven links") {
  const Model fourbar = loadLinkage(std::string(MECHSYNTH_SOURCE_DIR) + "/examples/fourbar_paper.linkage");
  const PrescribedMotion crank{Constraints(fourbar)};
  CHECK(crank.nfree() == 6);
  CHECK(crank.keptRows().size() == 6);
  for (int c = 0; c < 3; ++c) CHECK(crank.reducedCoordinate()[static_cast<size_t>(c)] == -1);  // the crank, body 1

  const Model arm = parseLinkage(kArm, "arm");
  const PrescribedMotion chain{Constraints(arm)};
  CHECK(chain.nfree() == 6);  // link and rocker
  CHECK(chain.keptRows().size() == 6);

  // Without a driver nothing is prescribed; a model of driven links alone keeps them all.
  const Model lone = parseLinkage("point O = (0, 0)\npoint A = (10, 0)\nbody bar O A\nrevolute O ground bar\n"
                                  "drive bar angle = 90 * t\nsimulate t = 0 .. 1 samples 11\noutput A\n",
                                  "lone");
  CHECK(PrescribedMotion(Constraints(lone)).empty());
  const SimulationResult r = Simulator(lone).run(lone.nominal());
  REQUIRE_MESSAGE(r.summary.ok(), r.summary.briefReport());
  CHECK(r.points(10, 0) == doctest::Approx(0.0).epsilon(1e-9).scale(10));
  CHECK(r.points(10, 1) == doctest::Approx(10.0).epsilon(1e-9));
}

TEST_CASE("prescribed bodies: closed-form motion equals integrating every body (points, q, v, all sensitivities)") {
  // Both runs carry IDAS's error at 1e-10; they agree to a few times that.
  checkEquivalent(loadLinkage(std::string(MECHSYNTH_SOURCE_DIR) + "/examples/fourbar_paper.linkage"), 1e-10, 1e-7);
  checkEquivalent(loadLinkage(std::string(MECHSYNTH_SOURCE_DIR) + "/examples/jansen_leg.linkage"), 1e-10, 1e-7);
  checkEquivalent(parseLinkage(kArm, "arm"), 1e-10, 1e-7);
  // The shoulder as ground's angle relative to the upper arm: the driver moves body i of its joint.
  std::string reversed = kArm;
  reversed.replace(reversed.find("revolute O ground upper"), 23, "revolute O upper ground");
  reversed.replace(reversed.find("drive upper angle"), 17, "drive revolute O angle");
  const Model arm2 = parseLinkage(reversed, "arm2");
  CHECK(PrescribedMotion(Constraints(arm2)).nfree() == 6);
  checkEquivalent(arm2, 1e-10, 1e-7);
}
