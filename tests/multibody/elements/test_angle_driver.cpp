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
  const int nq = m.nq(), nc = m.nc(), np = m.np();
  std::vector<int> all(static_cast<size_t>(np));
  for (int k = 0; k < np; ++k) all[static_cast<size_t>(k)] = k;
  const std::vector<double> p = m.nominal();
  const Geometry geo = computeGeometry(m, p, all);
  const Eigen::VectorXd q = test::randomState(m, rng, m.lengthScale()), lambda = test::randomVector(nc, rng);
  const Eigen::VectorXd p0 = Eigen::Map<const Eigen::VectorXd>(p.data(), np);
  std::uniform_real_distribution<double> ut(m.span().t0, m.span().t1);
  const double t = ut(rng), ht = 1e-5 * (m.span().t1 - m.span().t0), hq = 1e-6;
  double worst = 0.0;
  for (size_t k = 0; k < m.drivers().size(); ++k) {
    const AngleDriverConstraint e(m, m.drivers()[k], static_cast<int>(k), m.driverRow(DriverIndex(static_cast<int>(k))));
    auto phiAt = [&](const GeometryT<double>& g, const Eigen::VectorXd& qq, double tt) {
      Eigen::VectorXd out = Eigen::VectorXd::Zero(nc);
      e.phi(g, qq.data(), tt, out.data());
      return out;
    };
    Eigen::MatrixXd Phi_q = Eigen::MatrixXd::Zero(nc, nq);
    e.forEachPhiq<double>([&](int r, int c, double x) { Phi_q(r, c) += x; });
    worst = std::max(worst, test::relativeError(Phi_q, test::centralJacobian([&](const Eigen::VectorXd& x) {
                                                  return phiAt(geo.value, x, t);
                                                }, q, nc, hq)));
    // Phi_t and gamma = -Phi_tt (Phi_q is constant, so no velocity terms)
    Eigen::VectorXd phiT = Eigen::VectorXd::Zero(nc), phiT1 = phiT, phiT0 = phiT, gamma = phiT;
    e.phiT(t, phiT.data());
    e.phiT(t + ht, phiT1.data());
    e.phiT(t - ht, phiT0.data());
    e.gamma(t, gamma.data());
    const Eigen::VectorXd fdT = (phiAt(geo.value, q, t + ht) - phiAt(geo.value, q, t - ht)) / (2 * ht);
    worst = std::max(worst, test::relativeError(phiT, fdT));
    worst = std::max(worst, test::relativeError(gamma, -(phiT1 - phiT0) / (2 * ht)));
    if (np > 0) {
      Eigen::MatrixXd Phi_p = Eigen::MatrixXd::Zero(nc, np);
      for (int j = 0; j < np; ++j) e.addPhi_p(geo, j, Phi_p.col(j).data());
      worst = std::max(worst, test::relativeError(Phi_p, test::centralJacobian([&](const Eigen::VectorXd& pp) {
                                                    const std::vector<double> pv(pp.data(), pp.data() + np);
                                                    return phiAt(computeGeometry(m, pv, {}).value, q, t);
                                                  }, p0, nc, 1e-6 * m.lengthScale())));
      const Eigen::MatrixXd dq = Eigen::MatrixXd::Random(nq, np);
      using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
      const RowMajor dqr = dq;
      RowMajor res = RowMajor::Zero(nc, np);
      e.sensitivityResidual(geo, np, dqr.data(), res.data());
      worst = std::max(worst, test::relativeError(res.row(e.row), (Phi_q * dq + Phi_p).row(e.row)));
    }
    // the torque on body j is the angle entry of -Phi_q^T lambda
    const Eigen::VectorXd gen = -Phi_q.transpose() * lambda;
    if (e.bj >= 0) worst = std::max(worst, std::abs(gen(3 * e.bj + 2) - e.torqueOnJ(lambda.data())));
    // a configuration at the driven angle satisfies the row
    Eigen::VectorXd qa = q;
    qa(3 * e.bj + 2) = (e.bi >= 0 ? q(3 * e.bi + 2) : 0.0) + e.angle(geo.value, t);
    worst = std::max(worst, std::abs(phiAt(geo.value, qa, t)(e.row)));
  }
  return worst;
}

}  // namespace

TEST_CASE("angle driver: Phi_q, Phi_t, gamma, Phi_p, torque and angle against central differences") {
  for (std::uint64_t seed : {3u, 4u}) {
    std::mt19937_64 rng(seed);
    const auto models = test::randomModels(3, seed);
    REQUIRE(models.size() >= 12);
    for (const auto& m : models) {
      CAPTURE(writeLinkage(m));
      CHECK(worstError(m, rng) < 1e-7);
    }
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
    CHECK(worstError(six, rng) < 1e-7);
  }
}
