// The angle driver's blocks against central differences: Phi_q in q, Phi_t
// and gamma = -Phi_tt in t, Phi_p through the geometry, the batched
// sensitivity residual, its driving torque and its driven angle; on random
// linkages (constant-speed cranks) and on a two-link arm whose drivers follow
// polynomial and harmonic laws, one of them relative to a moving body.
#include "element_checks.hpp"

#include "mechsynth/multibody/elements/angle_driver.hpp"

using namespace mechsynth;
using namespace mechsynth::multibody;

namespace {

double worstError(const Model& m, std::mt19937_64& rng) {
  const Geometry geo = computeGeometry(m, m.nominal(), {});
  const double t = std::uniform_real_distribution<double>(m.span().t0, m.span().t1)(rng);
  double worst = 0.0;
  for (size_t k = 0; k < m.drivers().size(); ++k) {
    const AngleDriverConstraint e(m, m.drivers()[k], static_cast<int>(k), m.driverRow(DriverIndex(static_cast<int>(k))));
    worst = std::max(worst, test::elementWorstError(m, e, rng, t));
    const Eigen::VectorXd q = test::randomState(m, rng, m.lengthScale()), lambda = test::randomVector(m.nc(), rng);
    const Frames<double> fr = test::framesOf(q);
    // the torque on body j is the angle entry of -Phi_q^T lambda
    Eigen::MatrixXd Phi_q = Eigen::MatrixXd::Zero(m.nc(), m.nq());
    e.forEachPhiq(geo.value, q.data(), fr, [&](int r, int c, double x) { Phi_q(r, c) += x; });
    const Eigen::VectorXd gen = -Phi_q.transpose() * lambda;
    if (e.bj >= 0) worst = std::max(worst, std::abs(gen(3 * e.bj + 2) - e.torqueOnJ(lambda.data())));
    // a configuration at the driven angle satisfies the row
    Eigen::VectorXd qa = q, out = Eigen::VectorXd::Zero(m.nc());
    qa(3 * e.bj + 2) = (e.bi >= 0 ? q(3 * e.bi + 2) : 0.0) + e.angle(geo.value, t);
    e.phi(geo.value, qa.data(), test::framesOf(qa), t, out.data());
    worst = std::max(worst, std::abs(out(e.row)));
  }
  return worst;
}

}  // namespace

TEST_CASE("angle driver: Phi_q, Phi_t, gamma, Phi_p, torque and angle against central differences") {
  for (std::uint64_t seed : {3u, 4u}) {
    test::checkOnRandomModels(seed, worstError);
    // time-varying laws: a two-link arm, its shoulder on a polynomial, its
    // elbow driven relative to the upper arm harmonically
    const Model six = parseLinkage(
        "param xA = 70 in [0, 140]\n"
        "point O1 = (0, 0)\npoint A = (xA, 120)\npoint B = (280, 130)\n"
        "body upper O1 A\nbody fore A B\n"
        "revolute O1 ground upper\nrevolute A upper fore\n"
        "drive upper angle = 30 * t + 40 * t * t - 7 * t * t * t\n"
        "drive revolute A angle = 15 * sin(200 * t + 20)\n"
        "simulate t = 0 .. 1 samples 11\noutput B\n",
        "arm.linkage");
    std::mt19937_64 rng(seed);
    CHECK(worstError(six, rng) < 1e-7);
  }
}
