// The spring-damper's blocks against central differences on seeded chains
// (body-body and body-ground springs, a damper, free length and attachments
// from parameters): dQ/dq and dQ/dv, dQ/dp through the geometry, and its
// potential energy, whose negative gradient is Q at rest (v = 0).
#include "element_checks.hpp"

#include "mechsynth/multibody/elements/spring_damper.hpp"

using namespace mechsynth;
using namespace mechsynth::multibody;

TEST_CASE("spring-damper: dQ/dq, dQ/dv, dQ/dp and its potential energy against central differences") {
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    const Model m = test::forcedChain(seed);
    REQUIRE(m.springs().size() == 2);
    const int nq = m.nq(), np = m.np();
    std::vector<int> all(static_cast<size_t>(np));
    for (int k = 0; k < np; ++k) all[static_cast<size_t>(k)] = k;
    const std::vector<double> p = m.nominal();
    const Eigen::VectorXd p0 = Eigen::Map<const Eigen::VectorXd>(p.data(), np);
    const Geometry geo = computeGeometry(m, p, all);
    std::mt19937_64 rng(seed);
    const Eigen::VectorXd q = test::randomState(m, rng, m.lengthScale()), v = 100.0 * test::randomVector(nq, rng);
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(nq);
    for (size_t k = 0; k < m.springs().size(); ++k) {
      CAPTURE(seed);
      CAPTURE(k);
      const SpringDamperForce e(m, m.springs()[k], static_cast<int>(k));
      auto Q = [&](const GeometryT<double>& g, const Eigen::VectorXd& qq, const Eigen::VectorXd& vv) {
        Eigen::VectorXd out = Eigen::VectorXd::Zero(nq);
        e.addQ(g, qq.data(), vv.data(), out.data());
        return out;
      };
      Eigen::MatrixXd J = Eigen::MatrixXd::Zero(nq, 2 * nq);
      e.forEachJacobian(geo.value, q.data(), v.data(), nq, [&](int r, int c, double x) { J(r, c) += x; });
      const Eigen::MatrixXd fdq = test::centralJacobian([&](const Eigen::VectorXd& x) { return Q(geo.value, x, v); }, q, nq, 1e-6);
      const Eigen::MatrixXd fdv = test::centralJacobian([&](const Eigen::VectorXd& x) { return Q(geo.value, q, x); }, v, nq, 1e-4);
      CHECK(test::relativeError(J.leftCols(nq), fdq) < 1e-7);
      CHECK(test::relativeError(J.rightCols(nq), fdv) < 1e-7);
      CHECK(fdq.cwiseAbs().maxCoeff() > 1e-3);  // the check is not vacuous
      Eigen::MatrixXd Qp = Eigen::MatrixXd::Zero(nq, np);
      for (int j = 0; j < np; ++j) e.addQ_p(geo, q.data(), v.data(), j, Qp.col(j).data());
      const Eigen::MatrixXd fdp = test::centralJacobian([&](const Eigen::VectorXd& pp) {
        const std::vector<double> pv(pp.data(), pp.data() + np);
        return Q(computeGeometry(m, pv, {}).value, q, v);
      }, p0, nq, 1e-5 * m.lengthScale());
      CHECK(test::relativeError(Qp, fdp) < 1e-7);
      CHECK(fdp.cwiseAbs().maxCoeff() > 1e-3);
      // conservative part: Q(q, 0) = -dV/dq
      const Eigen::MatrixXd gradV = test::centralJacobian([&](const Eigen::VectorXd& x) {
        return Eigen::VectorXd::Constant(1, e.potentialEnergy(geo.value, x.data()));
      }, q, 1, 1e-6);
      CHECK(test::relativeError(-gradV.transpose(), Q(geo.value, q, zero)) < 1e-7);
    }
  }
}
