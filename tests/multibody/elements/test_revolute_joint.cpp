// The revolute joint's blocks against central differences, on random
// linkages of every family at random (unassembled) configurations: Phi_q,
// (Phi_q v)_q and gamma, (Phi_q^T lambda)_q, the parameter derivatives
// through the geometry, the batched sensitivity residual and its reaction.
#include "element_checks.hpp"

#include "mechsynth/multibody/elements/revolute_joint.hpp"

using namespace mechsynth;
using namespace mechsynth::multibody;

namespace {

// Every block's relative error against central differences, the largest.
double worstError(const Model& m, std::mt19937_64& rng) {
  const int nq = m.nq(), nc = m.nc(), np = m.np();
  std::vector<int> all(static_cast<size_t>(np));
  for (int k = 0; k < np; ++k) all[static_cast<size_t>(k)] = k;
  const std::vector<double> p = m.nominal();
  const Geometry geo = computeGeometry(m, p, all);
  const double L = m.lengthScale(), hq = 1e-6, hp = 1e-6 * L;
  const Eigen::VectorXd q = test::randomState(m, rng, L), v = test::randomVector(nq, rng),
                        lambda = test::randomVector(nc, rng);
  const Frames<double> fr = test::framesOf(q);
  auto geometryAt = [&](const Eigen::VectorXd& pp) {
    return computeGeometry(m, std::vector<double>(pp.data(), pp.data() + pp.size()), {}).value;
  };
  const Eigen::VectorXd p0 = Eigen::Map<const Eigen::VectorXd>(p.data(), np);
  double worst = 0.0;
  for (size_t k = 0; k < m.joints().size(); ++k) {
    const RevoluteConstraint e(m, m.joints()[k], m.jointRow(JointIndex(static_cast<int>(k))));
    auto phiAt = [&](const GeometryT<double>& g, const Eigen::VectorXd& qq) {
      Eigen::VectorXd out = Eigen::VectorXd::Zero(nc);
      e.phi(g, qq.data(), test::framesOf(qq), out.data());
      return out;
    };
    auto phiQ = [&](const GeometryT<double>& g, const Eigen::VectorXd& qq) {
      Eigen::MatrixXd J = Eigen::MatrixXd::Zero(nc, nq);
      e.forEachPhiq(g, test::framesOf(qq), [&](int r, int c, double x) { J(r, c) += x; });
      return J;
    };
    const Eigen::MatrixXd Phi_q = phiQ(geo.value, q);
    worst = std::max(worst, test::relativeError(
                                Phi_q, test::centralJacobian([&](const Eigen::VectorXd& x) { return phiAt(geo.value, x); },
                                                             q, nc, hq)));
    // (Phi_q v)_q and gamma = -(Phi_q v)_q v (no explicit time)
    Eigen::MatrixXd PhiqV_q = Eigen::MatrixXd::Zero(nc, nq);
    e.forEachPhiqV_q(geo.value, fr, v.data(), [&](int r, int c, double x) { PhiqV_q(r, c) += x; });
    const Eigen::MatrixXd fdV = test::centralJacobian(
        [&](const Eigen::VectorXd& x) { return Eigen::VectorXd(phiQ(geo.value, x) * v); }, q, nc, hq);
    worst = std::max(worst, test::relativeError(PhiqV_q, fdV));
    Eigen::VectorXd gamma = Eigen::VectorXd::Zero(nc);
    e.gamma(geo.value, fr, v.data(), gamma.data());
    worst = std::max(worst, test::relativeError(gamma, -fdV * v));
    // (Phi_q^T lambda)_q
    Eigen::MatrixXd PhiqTL_q = Eigen::MatrixXd::Zero(nq, nq);
    e.forEachPhiqTL_q(geo.value, fr, lambda.data(), [&](int r, int c, double x) { PhiqTL_q(r, c) += x; });
    worst = std::max(worst, test::relativeError(PhiqTL_q, test::centralJacobian([&](const Eigen::VectorXd& x) {
                                                  return Eigen::VectorXd(phiQ(geo.value, x).transpose() * lambda);
                                                }, q, nq, hq)));
    // through the parameters: Phi_p, (Phi_q v)_p, (Phi_q^T lambda)_p
    if (np > 0) {
      Eigen::MatrixXd Phi_p = Eigen::MatrixXd::Zero(nc, np), PhiqV_p = Phi_p, PhiqTL_p = Eigen::MatrixXd::Zero(nq, np);
      for (int j = 0; j < np; ++j) {
        e.addPhi_p(geo, fr, j, Phi_p.col(j).data());
        e.addPhiqV_p(geo, fr, v.data(), j, PhiqV_p.col(j).data());
        e.addPhiqTL_p(geo, fr, lambda.data(), j, PhiqTL_p.col(j).data());
      }
      worst = std::max(worst, test::relativeError(Phi_p, test::centralJacobian([&](const Eigen::VectorXd& pp) {
                                                    return phiAt(geometryAt(pp), q);
                                                  }, p0, nc, hp)));
      worst = std::max(worst, test::relativeError(PhiqV_p, test::centralJacobian([&](const Eigen::VectorXd& pp) {
                                                    return Eigen::VectorXd(phiQ(geometryAt(pp), q) * v);
                                                  }, p0, nc, hp)));
      worst = std::max(worst, test::relativeError(PhiqTL_p, test::centralJacobian([&](const Eigen::VectorXd& pp) {
                                                    return Eigen::VectorXd(phiQ(geometryAt(pp), q).transpose() * lambda);
                                                  }, p0, nq, hp)));
      // the batched residual Phi_q dq/dp + Phi_p, row-major
      const Eigen::MatrixXd dq = Eigen::MatrixXd::Random(nq, np);
      using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
      const RowMajor dqr = dq;
      RowMajor res = RowMajor::Zero(nc, np);
      e.sensitivityResidual(geo, fr, np, dqr.data(), res.data());
      const Eigen::MatrixXd expect = Phi_q * dq + Phi_p;
      for (int r = e.row; r < e.row + RevoluteConstraint::kRows; ++r)
        worst = std::max(worst, test::relativeError(res.row(r), expect.row(r)));
    }
    // the reaction: -Phi_q^T lambda is +force on body j and -force on body i
    const Eigen::VectorXd gen = -Phi_q.transpose() * lambda;
    const Vec2<double> F = e.forceOnJ(lambda.data());
    if (e.bj >= 0) worst = std::max(worst, (gen.segment<2>(3 * e.bj) - F).cwiseAbs().maxCoeff());
    if (e.bi >= 0) worst = std::max(worst, (gen.segment<2>(3 * e.bi) + F).cwiseAbs().maxCoeff());
  }
  return worst;
}

}  // namespace

TEST_CASE("revolute joint: Phi_q, (Phi_q v)_q, gamma, (Phi_q^T lambda)_q, parameter derivatives and reaction "
          "against central differences on random linkages") {
  for (std::uint64_t seed : {1u, 2u}) {
    std::mt19937_64 rng(seed);
    const auto models = test::randomModels(3, seed);
    REQUIRE(models.size() >= 12);
    for (const auto& m : models) {
      CAPTURE(writeLinkage(m));
      CHECK(worstError(m, rng) < 1e-7);
    }
  }
}
