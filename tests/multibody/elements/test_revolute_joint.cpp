// The revolute joint's blocks against central differences, on random
// linkages of every family at random (unassembled) configurations: Phi_q,
// (Phi_q v)_q and gamma, (Phi_q^T lambda)_q, the parameter derivatives
// through the geometry, the batched sensitivity residual and its reaction.
#include "element_checks.hpp"

#include "mechsynth/multibody/elements/revolute_joint.hpp"

using namespace mechsynth;
using namespace mechsynth::multibody;

namespace {

// Every block's relative error against central differences, and the
// reaction's: -Phi_q^T lambda is +force on body j and -force on body i.
double worstError(const Model& m, std::mt19937_64& rng) {
  const Geometry geo = computeGeometry(m, m.nominal(), {});
  double worst = 0.0;
  for (size_t k = 0; k < m.joints().size(); ++k) {
    const RevoluteConstraint e(m, m.joints()[k], static_cast<int>(k), m.jointRow(JointIndex(static_cast<int>(k))));
    worst = std::max(worst, test::elementWorstError(m, e, rng, 0.3));
    const Eigen::VectorXd q = test::randomState(m, rng, m.lengthScale()), lambda = test::randomVector(m.nc(), rng);
    Eigen::MatrixXd Phi_q = Eigen::MatrixXd::Zero(m.nc(), m.nq());
    e.forEachPhiq(geo.value, q.data(), test::framesOf(q), [&](int r, int c, double x) { Phi_q(r, c) += x; });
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
    test::checkOnRandomModels(seed, worstError);
  }
}
