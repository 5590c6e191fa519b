#include "mechsynth/multibody/analysis/inverse_dynamics.hpp"

#include <Eigen/Dense>

#include "mechsynth/multibody/dae/constraints.hpp"
#include "mechsynth/multibody/dae/forces.hpp"

namespace mechsynth::multibody {

Eigen::MatrixXd kinematicMultipliers(const Model& model, std::span<const double> p, const SimulationResult& r) {
  const Geometry geo = computeGeometry(model, p, {});
  const auto& g = geo.value;
  const Constraints con(model);  // the independent rows: the accelerations
  const Constraints all = Constraints::allRows(model);  // every row: the multipliers
  const bool redundant = !model.redundantRows().empty();
  const Forces forces(model);
  const int nq = model.nq(), nc = model.nc();
  const auto& bodies = model.bodies();
  // centre of mass of each moving body in its frame
  std::vector<Vec2<double>> sc(bodies.size(), Vec2<double>::Zero());
  for (size_t b = 1; b < bodies.size(); ++b) {
    if (!bodies[b].mass) continue;
    PointExpr com = bodies[b].mass->com.value_or(PointExpr{0.0, 0.0});
    if (!bodies[b].mass->com) {
      com = model.points()[bodies[b].points[0].u()].p0;
      for (size_t k = 1; k < bodies[b].points.size(); ++k) com = com + model.points()[bodies[b].points[k].u()].p0;
      com = com / Expr(static_cast<double>(bodies[b].points.size()));
    }
    const Vec2<double> w(com.x.eval<double>(p), com.y.eval<double>(p));
    const auto k = static_cast<Eigen::Index>(3 * (b - 1));
    const Vec2<double> d = w - g.q0.segment<2>(k);
    const double c = std::cos(g.q0(k + 2)), s = std::sin(g.q0(k + 2));
    sc[b] = Vec2<double>(c * d.x() + s * d.y(), -s * d.x() + c * d.y());
  }
  const auto& lg = model.physicalLayout();
  const Vec2<double> gravity(g.physical[static_cast<size_t>(lg.gravity)], g.physical[static_cast<size_t>(lg.gravity + 1)]);
  Eigen::MatrixXd lambda(r.t.size(), nc);
  Eigen::MatrixXd Phi_q(con.nc(), nq), Phi_all(redundant ? nc : 0, nq);
  Eigen::VectorXd gam(con.nc()), Q(nq);
  Frames<double> fr;
  for (Eigen::Index k = 0; k < r.t.size(); ++k) {
    const Eigen::VectorXd q = r.q.row(k).transpose(), v = r.v.row(k).transpose();
    con.frames(q.data(), fr);
    Phi_q.setZero();
    con.forEachPhiq(g, q.data(), fr, [&](int i, int j, double x) { Phi_q(i, j) += x; });
    con.gamma(g, q.data(), fr, v.data(), r.t(k), gam.data());
    const Eigen::PartialPivLU<Eigen::MatrixXd> lu(Phi_q);
    const Eigen::VectorXd a = lu.solve(gam);
    Q.setZero();
    forces.addElementForces(g, q.data(), v.data(), Q.data());
    for (size_t b = 1; b < bodies.size(); ++b) {
      if (!bodies[b].mass) continue;
      const int o = 3 * static_cast<int>(b - 1);
      const double m = g.mass(o), J = g.mass(o + 2);
      const double c = std::cos(q(o + 2)), s = std::sin(q(o + 2));
      const Vec2<double> rc(c * sc[b].x() - s * sc[b].y(), s * sc[b].x() + c * sc[b].y());
      const Vec2<double> prc(-rc.y(), rc.x());
      const double w = v(o + 2), alpha = a(o + 2);
      const Vec2<double> ac = a.segment<2>(o) + alpha * prc - w * w * rc;
      const Vec2<double> F = m * (gravity - ac);  // applied minus inertial, at the centre of mass
      Q(o) += F.x();
      Q(o + 1) += F.y();
      Q(o + 2) += prc.dot(F) - J * alpha;
    }
    if (!redundant) {
      lambda.row(k) = Phi_q.transpose().partialPivLu().solve(Q).transpose();
      continue;
    }
    // A redundant set's reactions are not unique: the split of least norm.
    Phi_all.setZero();
    all.forEachPhiq(g, q.data(), fr, [&](int i, int j, double x) { Phi_all(i, j) += x; });
    lambda.row(k) = Phi_all.transpose().completeOrthogonalDecomposition().solve(Q).transpose();
  }
  return lambda;
}

Eigen::MatrixXd modelMultipliers(const Model& model, std::span<const double> p, const SimulationResult& r) {
  if (model.analysis() == Analysis::Kinematic) return kinematicMultipliers(model, p, r);
  if (model.redundantRows().empty()) return r.lambda;
  const Geometry geo = computeGeometry(model, p, {});
  const Constraints con(model), all = Constraints::allRows(model);
  const int nq = model.nq();
  Eigen::MatrixXd lambda(r.t.size(), model.nc()), Phi_q(con.nc(), nq), Phi_all(model.nc(), nq);
  Frames<double> fr;
  for (Eigen::Index k = 0; k < r.t.size(); ++k) {
    const Eigen::VectorXd q = r.q.row(k).transpose();
    con.frames(q.data(), fr);
    Phi_q.setZero(), Phi_all.setZero();
    con.forEachPhiq(geo.value, q.data(), fr, [&](int i, int j, double x) { Phi_q(i, j) += x; });
    all.forEachPhiq(geo.value, q.data(), fr, [&](int i, int j, double x) { Phi_all(i, j) += x; });
    const Eigen::VectorXd force = Phi_q.transpose() * r.lambda.row(k).transpose();
    lambda.row(k) = Phi_all.transpose().completeOrthogonalDecomposition().solve(force).transpose();
  }
  return lambda;
}

Eigen::MatrixXd driverTorques(const Model& model, const Eigen::MatrixXd& lambda) {
  // Each driver's row has +1 (an angle driver) or the unit axis (a linear
  // one) at the driven coordinates: it applies -lambda to the driven body.
  const auto nd = static_cast<Eigen::Index>(model.drivers().size());
  Eigen::MatrixXd tau(lambda.rows(), nd);
  for (Eigen::Index d = 0; d < nd; ++d) tau.col(d) = -lambda.col(model.driverRow(DriverIndex(static_cast<int>(d))));
  return tau;
}

}  // namespace mechsynth::multibody
