// Gravity and the constant torque: each generalised force is minus the
// gradient of its energy (gravity's potential, the torque's negative work),
// checked by central differences on seeded chains, and both are constant.
#include "element_checks.hpp"

#include "mechsynth/multibody/elements/constant_torque.hpp"
#include "mechsynth/multibody/elements/gravity.hpp"

using namespace mechsynth;
using namespace mechsynth::multibody;

TEST_CASE("gravity: Q = -dV/dq (central differences) and the weight m g on the body's coordinates") {
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    const Model m = test::forcedChain(seed);
    std::mt19937_64 rng(seed);
    const Eigen::VectorXd q = test::randomState(m, rng, m.lengthScale());
    const std::vector<double> p = m.nominal();
    const auto g = evaluateGeometry<double>(m, std::span<const double>(p));
    const Eigen::Vector2d gravity = m.gravityAt(p);
    for (size_t b = 1; b < m.bodies().size(); ++b) {
      const GravityForce e(m, static_cast<int>(b - 1));
      const double mass = m.bodies()[b].mass->mass.eval<double>(std::span<const double>(p));
      Eigen::VectorXd Q = Eigen::VectorXd::Zero(m.nq());
      e.addQ(g, Q.data());
      CHECK((Q.segment<2>(3 * static_cast<Eigen::Index>(b - 1)) - mass * gravity).norm() < 1e-12 * gravity.norm());
      const Eigen::MatrixXd grad = test::centralJacobian([&](const Eigen::VectorXd& x) {
        double V = 0.0;
        e.addPotentialEnergy(g, x.data(), V);
        return Eigen::VectorXd::Constant(1, V);
      }, q, 1, 1e-3);
      CHECK(test::relativeError(-grad.transpose(), Q) < 1e-9);
    }
  }
}

TEST_CASE("constant torque: Q = dW/dq (central differences of its work), on the body's angle only") {
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    const Model m = test::forcedChain(seed);
    REQUIRE(m.torques().size() == 2);
    std::mt19937_64 rng(seed);
    const Eigen::VectorXd q0 = test::randomState(m, rng, m.lengthScale()), q = test::randomState(m, rng, m.lengthScale());
    const std::vector<double> p = m.nominal();
    const auto g = evaluateGeometry<double>(m, std::span<const double>(p));
    for (size_t k = 0; k < m.torques().size(); ++k) {
      const auto& t = m.torques()[k];
      const ConstantTorqueForce e(m, t, static_cast<int>(k));
      const double tau = t.value.eval<double>(std::span<const double>(p));
      Eigen::VectorXd Q = Eigen::VectorXd::Zero(m.nq());
      e.addQ(g, Q.data());
      CHECK(Q(3 * (t.body.value - 1) + 2) == tau);
      CHECK(Q.cwiseAbs().sum() == doctest::Approx(std::abs(tau)).epsilon(1e-15));
      const Eigen::MatrixXd grad = test::centralJacobian([&](const Eigen::VectorXd& x) {
        return Eigen::VectorXd::Constant(1, e.work(g, q0.data(), x.data()));
      }, q, 1, 1e-3);
      CHECK(test::relativeError(grad.transpose(), Q) < 1e-9);
      CHECK(e.work(g, q0.data(), q0.data()) == 0.0);
    }
  }
}
