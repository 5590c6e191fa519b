#include "multibody/dae/forces.hpp"

namespace mechsynth::multibody {

Forces::Forces(const Model& model)
    : nq_(model.nq()),
      mass_(Eigen::VectorXd::Zero(model.nq())),
      gravity_(Eigen::VectorXd::Zero(model.nq())),
      torque_(Eigen::VectorXd::Zero(model.nq())) {
  const auto& bodies = model.bodies();
  for (size_t b = 1; b < bodies.size(); ++b) {
    const auto k = static_cast<Eigen::Index>(3 * (b - 1));
    if (!bodies[b].mass) continue;
    const double m = bodies[b].mass->mass;
    mass_.segment(k, 3) << m, m, bodies[b].mass->inertia;
    gravity_.segment(k, 2) = m * model.gravity();
  }
  for (const auto& t : model.torques())
    if (t.body.value > 0) torque_(3 * (t.body.value - 1) + 2) += t.value;
  for (const auto& s : model.springs())
    springs_.push_back({s.body_a.value - 1, s.body_b.value - 1, model.attachment(s.body_a, s.a),
                        model.attachment(s.body_b, s.b), s.stiffness, s.damping});
}

void Forces::springDerivatives(const GeometryT<double>& g, size_t index, const double* q, const double* v,
                               Eigen::Matrix<double, 6, 17>& d) const {
  using D17 = Eigen::AutoDiffScalar<Eigen::Matrix<double, 17, 1>>;
  const auto& sp = springs_[index];
  auto var = [](double x, int k) { return D17(x, 17, k); };
  D17 qa[3], qb[3], va[3], vb[3];
  for (int c = 0; c < 3; ++c) {
    qa[c] = var(sp.ba >= 0 ? q[3 * sp.ba + c] : 0.0, c);
    qb[c] = var(sp.bb >= 0 ? q[3 * sp.bb + c] : 0.0, 3 + c);
    va[c] = var(sp.ba >= 0 ? v[3 * sp.ba + c] : 0.0, 6 + c);
    vb[c] = var(sp.bb >= 0 ? v[3 * sp.bb + c] : 0.0, 9 + c);
  }
  const auto& sa = g.s[static_cast<size_t>(sp.aa)];
  const auto& sb = g.s[static_cast<size_t>(sp.ab)];
  const Vec2<D17> sad(var(sa.x(), 12), var(sa.y(), 13)), sbd(var(sb.x(), 14), var(sb.y(), 15));
  const D17 L0 = var(g.free_length[index], 16);
  D17 Qa[3], Qb[3];
  springKernel(sp, qa, qb, va, vb, sad, sbd, L0, Qa, Qb);
  for (int r = 0; r < 3; ++r) {
    d.row(r) = Qa[r].derivatives().transpose();
    d.row(3 + r) = Qb[r].derivatives().transpose();
  }
}

void Forces::addQ_p(const Geometry& g, const double* q, const double* v, int k, double* out) const {
  Eigen::Matrix<double, 6, 17> d;
  for (size_t n = 0; n < springs_.size(); ++n) {
    const auto& sp = springs_[n];
    springDerivatives(g.value, n, q, v, d);
    Eigen::Matrix<double, 5, 1> dg;
    dg << g.s_p(2 * sp.aa, k), g.s_p(2 * sp.aa + 1, k), g.s_p(2 * sp.ab, k), g.s_p(2 * sp.ab + 1, k),
        g.length_p(static_cast<Eigen::Index>(n), k);
    const Eigen::Matrix<double, 6, 1> dQ = d.rightCols<5>() * dg;
    for (int r = 0; r < 3; ++r) {
      if (sp.ba >= 0) out[3 * sp.ba + r] += dQ(r);
      if (sp.bb >= 0) out[3 * sp.bb + r] += dQ(3 + r);
    }
  }
}

double Forces::kineticEnergy(const double* v) const {
  double T = 0.0;
  for (int k = 0; k < nq_; ++k) T += 0.5 * mass_(k) * v[k] * v[k];
  return T;
}

double Forces::potentialEnergy(const GeometryT<double>& g, const double* q) const {
  double V = 0.0;
  for (int k = 0; k < nq_; ++k) V -= gravity_(k) * q[k];
  for (size_t n = 0; n < springs_.size(); ++n) {
    const auto& sp = springs_[n];
    auto world = [&](int b, int att) -> Vec2<double> {
      const auto& s = g.s[static_cast<size_t>(att)];
      if (b < 0) return s;
      const double c = std::cos(q[3 * b + 2]), sn = std::sin(q[3 * b + 2]);
      return Vec2<double>(q[3 * b] + c * s.x() - sn * s.y(), q[3 * b + 1] + sn * s.x() + c * s.y());
    };
    const double L = (world(sp.bb, sp.ab) - world(sp.ba, sp.aa)).norm();
    V += 0.5 * sp.k * (L - g.free_length[n]) * (L - g.free_length[n]);
  }
  return V;
}

}  // namespace mechsynth::multibody
