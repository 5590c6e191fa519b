// The prismatic joint's, the pin-in-slot joint's and the linear driver's
// blocks against central differences, on seeded models where the guide is
// ground and where it is a turning body, the axis given by an angle
// parameter or by a second point:
// Phi_q, (Phi_q v)_q and gamma, (Phi_q^T lambda)_q, the parameter derivatives
// through the geometry and the batched sensitivity residual.
#include "element_checks.hpp"

#include "mechsynth/multibody/builder/model_builder.hpp"
#include "mechsynth/multibody/elements/linear_driver.hpp"
#include "mechsynth/multibody/elements/prismatic_joint.hpp"

using namespace mechsynth;
using namespace mechsynth::multibody;

namespace {

// A slider on a guide: the guide is ground (axis at an angle parameter) or a
// body turning about O2 (axis toward its second point G); a linear driver
// moves the slider, an angle driver the guide. With `pin`, the slider's
// point is a pin in a slot of the guide and a third driver turns it.
// Seeded positions.
Model sliderOnGuide(bool moving_guide, std::uint64_t seed, bool pin = false) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  ModelBuilder b;
  const Expr bx = b.addParameter("bx", 80 + 20 * u(rng), 0, 200), by = b.addParameter("by", 30 + 20 * u(rng), 0, 200);
  const Expr alpha = b.addParameter("alpha", 0.3 + 0.2 * u(rng), -1, 1);
  const Expr gx = b.addParameter("gx", 150 + 20 * u(rng), 0, 300);
  const PointIndex B = b.addPoint("B", {bx, by});
  const PointIndex C = b.addPoint("C", {bx + 30.0, by + 10.0 * u(rng)});
  BodyIndex guide = kGround;
  PrismaticIndex pj;
  if (moving_guide) {
    const PointIndex O2 = b.addPoint("O2", {0.0, 0.0});
    const PointIndex G = b.addPoint("G", {gx, 0.5 * by + 5.0});
    guide = b.addBody("guide", {O2, G});
    b.addRevolute("O2", O2, kGround, guide);
    b.addBodyAngleDriver("turn", guide, MotionLaw::harmonic(0.3, 5.0, 0.2));
    const BodyIndex slider = b.addBody("slider", {B, C});
    pj = pin ? b.addPinInSlot("slide", B, guide, slider, std::nullopt, G)
             : b.addPrismatic("slide", B, guide, slider, std::nullopt, G);
    if (pin) b.addBodyAngleDriver("spin", slider, MotionLaw::harmonic(0.5, 3.0, 0.1));
  } else {
    const BodyIndex slider = b.addBody("slider", {B, C});
    pj = pin ? b.addPinInSlot("slide", B, kGround, slider, alpha) : b.addPrismatic("slide", B, kGround, slider, alpha);
    if (pin) b.addBodyAngleDriver("spin", slider, MotionLaw::harmonic(0.5, 3.0, 0.1));
  }
  b.addSlideDriver("push", pj, MotionLaw::polynomial({0.0, 40.0, -25.0}));
  b.addOutput(C);
  return b.build();
}

// The element's blocks at (q, v, lambda) by its own functions and by central differences.
template <class E>
double worstError(const Model& m, const E& e, std::mt19937_64& rng, double t) {
  const int nq = m.nq(), nc = m.nc(), np = m.np();
  std::vector<int> all(static_cast<size_t>(np));
  for (int k = 0; k < np; ++k) all[static_cast<size_t>(k)] = k;
  const std::vector<double> p = m.nominal();
  const Eigen::VectorXd p0 = Eigen::Map<const Eigen::VectorXd>(p.data(), np);
  const Geometry geo = computeGeometry(m, p, all);
  const Eigen::VectorXd q = test::randomState(m, rng, m.lengthScale()), v = test::randomVector(nq, rng),
                        lambda = test::randomVector(nc, rng);
  const Frames<double> fr = test::framesOf(q);
  auto phiAt = [&](const GeometryT<double>& g, const Eigen::VectorXd& qq) {
    Eigen::VectorXd out = Eigen::VectorXd::Zero(nc);
    if constexpr (std::is_same_v<E, LinearDriverConstraint>) e.phi(g, qq.data(), test::framesOf(qq), t, out.data());
    else e.phi(g, qq.data(), test::framesOf(qq), out.data());
    return out;
  };
  auto phiQ = [&](const GeometryT<double>& g, const Eigen::VectorXd& qq) {
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(nc, nq);
    e.forEachPhiq(g, qq.data(), test::framesOf(qq), [&](int r, int c, double x) { J(r, c) += x; });
    return J;
  };
  auto geometryAt = [&](const Eigen::VectorXd& pp) {
    return computeGeometry(m, std::vector<double>(pp.data(), pp.data() + np), {}).value;
  };
  const double hq = 1e-6, hp = 1e-6 * m.lengthScale();
  double worst = 0.0;
  const Eigen::MatrixXd Phi_q = phiQ(geo.value, q);
  worst = std::max(worst, test::relativeError(Phi_q, test::centralJacobian([&](const Eigen::VectorXd& x) {
                                                return phiAt(geo.value, x);
                                              }, q, nc, hq)));
  Eigen::MatrixXd PhiqV_q = Eigen::MatrixXd::Zero(nc, nq);
  e.forEachPhiqV_q(geo.value, q.data(), fr, v.data(), [&](int r, int c, double x) { PhiqV_q(r, c) += x; });
  const Eigen::MatrixXd fdV = test::centralJacobian(
      [&](const Eigen::VectorXd& x) { return Eigen::VectorXd(phiQ(geo.value, x) * v); }, q, nc, hq);
  worst = std::max(worst, test::relativeError(PhiqV_q, fdV));
  // gamma = -(Phi_q v)_q v - Phi_tt: the law's second derivative for the driver
  Eigen::VectorXd gamma = Eigen::VectorXd::Zero(nc), phiTT = Eigen::VectorXd::Zero(nc);
  if constexpr (std::is_same_v<E, LinearDriverConstraint>) {
    e.gamma(geo.value, q.data(), fr, v.data(), t, gamma.data());
    phiTT(e.row) = -e.law.derivative(2, t);
    const double ht = 1e-4;  // Phi_t against differences in t
    Eigen::VectorXd phiT = Eigen::VectorXd::Zero(nc);
    e.phiT(t, phiT.data());
    auto phiAtT = [&](double tt) {
      Eigen::VectorXd out = Eigen::VectorXd::Zero(nc);
      e.phi(geo.value, q.data(), fr, tt, out.data());
      return out;
    };
    worst = std::max(worst, test::relativeError(phiT, (phiAtT(t + ht) - phiAtT(t - ht)) / (2 * ht)));
  } else {
    e.gamma(geo.value, q.data(), fr, v.data(), gamma.data());
  }
  worst = std::max(worst, test::relativeError(gamma, -fdV * v - phiTT));
  Eigen::MatrixXd PhiqTL_q = Eigen::MatrixXd::Zero(nq, nq);
  e.forEachPhiqTL_q(geo.value, q.data(), fr, lambda.data(), [&](int r, int c, double x) { PhiqTL_q(r, c) += x; });
  worst = std::max(worst, test::relativeError(PhiqTL_q, test::centralJacobian([&](const Eigen::VectorXd& x) {
                                                return Eigen::VectorXd(phiQ(geo.value, x).transpose() * lambda);
                                              }, q, nq, hq)));
  Eigen::MatrixXd Phi_p = Eigen::MatrixXd::Zero(nc, np), PhiqV_p = Phi_p, PhiqTL_p = Eigen::MatrixXd::Zero(nq, np);
  for (int j = 0; j < np; ++j) {
    e.addPhi_p(geo, q.data(), fr, j, Phi_p.col(j).data());
    e.addPhiqV_p(geo, q.data(), fr, v.data(), j, PhiqV_p.col(j).data());
    e.addPhiqTL_p(geo, q.data(), fr, lambda.data(), j, PhiqTL_p.col(j).data());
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
  const Eigen::MatrixXd dq = Eigen::MatrixXd::Random(nq, np);
  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  const RowMajor dqr = dq;
  RowMajor res = RowMajor::Zero(nc, np);
  e.sensitivityResidual(geo, q.data(), fr, np, dqr.data(), res.data());
  const Eigen::MatrixXd expect = Phi_q * dq + Phi_p;
  int rows = 0;
  if constexpr (requires { e.rows(); }) rows = e.rows();
  else rows = E::kRows;
  for (int r = e.row; r < e.row + rows; ++r) worst = std::max(worst, test::relativeError(res.row(r), expect.row(r)));
  CHECK(Phi_q.cwiseAbs().sum() > 0.5);  // not vacuous
  return worst;
}

}  // namespace

TEST_CASE("prismatic joint and linear driver: every block against central differences, fixed and turning guides") {
  for (std::uint64_t seed = 1; seed <= 6; ++seed)
    for (bool moving : {false, true}) {
      CAPTURE(seed);
      CAPTURE(moving);
      const Model m = sliderOnGuide(moving, seed);
      std::mt19937_64 rng(seed);
      const PrismaticConstraint pj(m, m.prismatics()[0], 0, m.prismaticRow(PrismaticIndex(0)));
      CHECK(pj.bi() == (moving ? 0 : -1));
      CHECK(worstError(m, pj, rng, 0.4) < 1e-7);
      const auto slide = static_cast<size_t>(m.drivers().size() - 1);
      const LinearDriverConstraint ld(m, m.drivers()[slide], m.driverRow(DriverIndex(static_cast<int>(slide))));
      CHECK(worstError(m, ld, rng, 0.4) < 1e-7);
    }
}

TEST_CASE("pin-in-slot joint: one row, every block against central differences, fixed and turning slots") {
  for (std::uint64_t seed = 1; seed <= 6; ++seed)
    for (bool moving : {false, true}) {
      CAPTURE(seed);
      CAPTURE(moving);
      const Model m = sliderOnGuide(moving, seed, true);
      REQUIRE(m.prismatics()[0].turns);
      CHECK(m.nc() == (moving ? 6 : 3));  // no lock row: the pin turns
      std::mt19937_64 rng(seed);
      const PrismaticConstraint slot(m, m.prismatics()[0], 0, m.prismaticRow(PrismaticIndex(0)));
      CHECK(slot.rows() == 1);
      CHECK(slot.acrossRow() == slot.row);
      CHECK(m.constraintName(slot.row) == "slot 'slide' (across the axis)");
      CHECK(worstError(m, slot, rng, 0.4) < 1e-7);
      const auto slide = static_cast<size_t>(m.drivers().size() - 1);  // the push, added last
      const LinearDriverConstraint ld(m, m.drivers()[slide], m.driverRow(DriverIndex(static_cast<int>(slide))));
      CHECK(worstError(m, ld, rng, 0.4) < 1e-7);
    }
}
