// The point force, and every applied force's derivative with respect to
// the parameters: on seeded two-link chains whose masses, inertias,
// stiffnesses, dampings, torques, forces (world- and body-fixed), gravity
// and attachments are all functions of parameters, dQ/dq against central
// differences in q, a world-fixed force's Q against -dV/dq, and
// Forces::addQ_p against central differences of Q in p (each parameter),
// relative error < 1e-7.
#include "element_checks.hpp"

#include "mechsynth/multibody/dae/forces.hpp"
#include "mechsynth/multibody/elements/point_force.hpp"

using namespace mechsynth;
using namespace mechsynth::multibody;

namespace {

/// A chain like forcedChain, with every physical value a parameter and two point forces.
Model physicalChain(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.5, 1.5);
  auto n = [&](double x) { return std::to_string(x * u(rng)); };
  auto param = [&](const char* name, double x) {
    const std::string v = n(x);
    return "param " + std::string(name) + " = " + v + " in [" + std::to_string(0.1 * std::stod(v)) + ", " +
           std::to_string(10 * std::stod(v)) + "]\n";
  };
  const std::string text =
      "units length mm angle deg time s mass kg\n" + param("a", 300) + param("m1", 1) + param("J2", 10000) +
      param("k", 5) + param("c", 0.2) + param("tau", 2000) + param("fx", 300) + param("fy", 500) + param("gy", 9810) +
      "point O = (0, 0)\n"
      "point A = (a, " + n(50) + ")\n"
      "point B = A + polar(" + n(200) + ", " + n(30) + ")\n"
      "point S = (a / 2, " + n(40) + ")\n"
      "point T = (A + B) / 2 + (0, " + n(40) + ")\n"
      "body upper O A S  mass m1 inertia m1 * a * a / 12\n"
      "body lower A B T  mass " + n(0.8) + " inertia J2\n"
      "revolute O ground upper\n"
      "revolute A upper lower\n"
      "spring inner S@upper T@lower stiffness k damping c\n"
      "torque motor upper tau\n"
      "force push S@upper (fx, -fy)\n"
      "force thrust B@lower (fy, fx / 2) in body\n"
      "gravity (" + n(100) + ", -gy)\n"
      "simulate t = 0 .. 1 samples 11\n"
      "output B\n";
  return parseLinkage(text, "physical_chain");
}

}  // namespace

TEST_CASE("point force: dQ/dq against central differences, world-fixed Q = -dV/dq, both frames") {
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    const Model m = physicalChain(seed);
    REQUIRE(m.analysis() == Analysis::Dynamic);
    REQUIRE(m.forces().size() == 2);
    const std::vector<double> p = m.nominal();
    const auto g = evaluateGeometry<double>(m, std::span<const double>(p));
    std::mt19937_64 rng(seed);
    const Eigen::VectorXd q = test::randomState(m, rng, m.lengthScale());
    for (size_t k = 0; k < m.forces().size(); ++k) {
      const PointForceElement e(m, m.forces()[k], static_cast<int>(k));
      CHECK(e.in_body == (k == 1));
      auto Q = [&](const Eigen::VectorXd& x) {
        Eigen::VectorXd out = Eigen::VectorXd::Zero(m.nq());
        e.addQ(g, x.data(), out.data());
        return out;
      };
      Eigen::MatrixXd J = Eigen::MatrixXd::Zero(m.nq(), m.nq());
      e.forEachJacobian(g, q.data(), [&](int r, int c, double v) { J(r, c) += v; });
      CHECK(test::relativeError(J, test::centralJacobian(Q, q, m.nq(), 1e-5)) < 1e-7);
      if (!e.in_body) {
        const Eigen::MatrixXd grad = test::centralJacobian(
            [&](const Eigen::VectorXd& x) { return Eigen::VectorXd::Constant(1, e.potentialEnergy(g, x.data())); }, q, 1,
            1e-4);
        CHECK(test::relativeError(-grad.transpose(), Q(q)) < 1e-7);
      }
    }
  }
}

TEST_CASE("applied forces: dQ/dp of every physical value and attachment against central differences in p") {
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    const Model m = physicalChain(seed);
    const Forces f(m);
    std::mt19937_64 rng(seed + 100);
    const Eigen::VectorXd q = test::randomState(m, rng, m.lengthScale());
    const Eigen::VectorXd v = test::randomVector(m.nq(), rng);
    const std::vector<double> p = m.nominal();
    std::vector<int> all(static_cast<size_t>(m.np()));
    for (int k = 0; k < m.np(); ++k) all[static_cast<size_t>(k)] = k;
    const Geometry geo = computeGeometry(m, p, all);
    auto Q = [&](const Eigen::VectorXd& x) {
      const std::vector<double> px(x.data(), x.data() + x.size());
      const auto g = evaluateGeometry<double>(m, std::span<const double>(px));
      Eigen::VectorXd out(m.nq());
      f.generalized(g, q.data(), v.data(), out.data());
      return out;
    };
    const Eigen::VectorXd p0 = Eigen::Map<const Eigen::VectorXd>(p.data(), m.np());
    Eigen::MatrixXd fd(m.nq(), m.np());
    for (int k = 0; k < m.np(); ++k) {
      const double h = 1e-5 * std::abs(p0(k));
      Eigen::VectorXd a = p0, b = p0;
      a(k) += h, b(k) -= h;
      fd.col(k) = (Q(a) - Q(b)) / (2 * h);
    }
    Eigen::MatrixXd dQ = Eigen::MatrixXd::Zero(m.nq(), m.np());
    for (int k = 0; k < m.np(); ++k) f.addQ_p(geo, q.data(), v.data(), k, dQ.col(k).data());
    CAPTURE(seed);
    CHECK((dQ - fd).cwiseAbs().maxCoeff() < 1e-7 * fd.cwiseAbs().maxCoeff());
    // and the mass matrix's derivative (m1 and J2 enter it)
    const Eigen::VectorXd M0 = geo.value.mass;
    CHECK(geo.mass_p.cwiseAbs().maxCoeff() > 0.0);
    for (int k = 0; k < m.np(); ++k) {
      const double h = 1e-5 * std::abs(p0(k));
      std::vector<double> a = p, b = p;
      a[static_cast<size_t>(k)] += h, b[static_cast<size_t>(k)] -= h;
      const Eigen::VectorXd dM = (evaluateGeometry<double>(m, std::span<const double>(a)).mass -
                                  evaluateGeometry<double>(m, std::span<const double>(b)).mass) / (2 * h);
      CHECK((geo.mass_p.col(k) - dM).cwiseAbs().maxCoeff() < 1e-7 * std::max(1.0, dM.cwiseAbs().maxCoeff()));
    }
  }
}
