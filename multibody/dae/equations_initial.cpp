// The initial values of a run (equations.hpp): consistent y, y' and their
// sensitivities at t0, in dual numbers of the geometry's derivatives, or
// kinematic analysis's in plain numbers (equations.cpp).
#include "mechsynth/multibody/dae/equations.hpp"

#include <algorithm>

#include <Eigen/Dense>
#include <Eigen/SparseCholesky>

#include "mechsynth/multibody/dae/dof.hpp"
#include "mechsynth/common/errors.hpp"

namespace mechsynth::multibody {

namespace {

using DualVector = Eigen::Matrix<Dual, Eigen::Dynamic, 1>;
using DualMatrix = Eigen::Matrix<Dual, Eigen::Dynamic, Eigen::Dynamic>;

double valueOf(const Dual& x) { return x.value(); }
double derivOf(const Dual& x, Eigen::Index k) { return x.derivatives().size() > k ? x.derivatives()(k) : 0.0; }

/// x = K^-1 b in dual numbers: K x = b and K dx = db - dK x.
DualVector solveDual(const DualMatrix& K, const DualVector& b, int ns) {
  const Eigen::MatrixXd Kv = K.unaryExpr([](const Dual& d) { return valueOf(d); });
  const Eigen::VectorXd bv = b.unaryExpr([](const Dual& d) { return valueOf(d); });
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(Kv);
  const Eigen::VectorXd x = lu.solve(bv);
  Eigen::MatrixXd dx(x.size(), ns);
  for (int k = 0; k < ns; ++k) {
    const Eigen::MatrixXd dK = K.unaryExpr([k](const Dual& d) { return derivOf(d, k); });
    const Eigen::VectorXd db = b.unaryExpr([k](const Dual& d) { return derivOf(d, k); });
    dx.col(k) = lu.solve(db - dK * x);
  }
  DualVector out(x.size());
  for (Eigen::Index i = 0; i < x.size(); ++i)  // no row of an empty dx: Eigen offsets its null data
    out(i) = ns > 0 ? Dual(x(i), dx.row(i).transpose()) : Dual(x(i), Eigen::VectorXd());
  return out;
}

}  // namespace

void Equations::initialValues(EquationsData& d, const Model& model, std::span<const double> p, double t0, Eigen::VectorXd& y,
                              Eigen::VectorXd& yp, std::vector<Eigen::VectorXd>& s,
                              std::vector<Eigen::VectorXd>& sp, Eigen::VectorXd& ypp) const {
  if (analysis_ == Analysis::Kinematic) return kinematicInitialValues(d, t0, y, yp, s, sp, ypp);
  ypp.resize(0);
  const auto& sens = d.geo->sens;
  const int ns = static_cast<int>(sens.size());
  const std::vector<Dual> pd = seedDuals(p, sens);
  const GeometryT<Dual> g = evaluateGeometry<Dual>(model, std::span<const Dual>(pd));
  const DualVector q0 = g.q0;

  Frames<Dual> f0;
  con_.frames(q0.data(), f0);
  DualMatrix Phi_q = DualMatrix::Constant(nc_, nq_, Dual(0.0));
  con_.forEachPhiq(g, q0.data(), f0, [&](int r, int c, const Dual& v) { Phi_q(r, c) += v; });
  Eigen::VectorXd phit(nc_);
  con_.phiT(t0, phit.data());

  DualVector qp0, vp0, lambda0;
  if (analysis_ == Analysis::Kinematic) {
    qp0 = solveDual(Phi_q, DualVector(-phit.cast<Dual>()), ns);
  } else {
    // Consistent velocities of least kinetic energy that meet the initial
    // rates R v = r, then accelerations and multipliers:
    //   [M C^T; C 0] [v; k] = [0; -Phi_t; r] with C = [Phi_q; R],
    //   [M Phi_q^T; Phi_q 0] [v'; lambda] = [Q; gamma].
    const int nr = static_cast<int>(rates_.size());
    const int nv = nq_ + nc_ + nr;
    DualMatrix Kv = DualMatrix::Constant(nv, nv, Dual(0.0));
    for (int k = 0; k < nq_; ++k) Kv(k, k) = g.mass(k);
    DualMatrix C = DualMatrix::Constant(nc_ + nr, nq_, Dual(0.0));
    C.topRows(nc_) = Phi_q;
    for (int r = 0; r < nr; ++r)
      rates_[static_cast<size_t>(r)].forEachColumn(g, q0.data(), f0, [&](int c, const Dual& v) { C(nc_ + r, c) += v; });
    Kv.topRightCorner(nq_, nc_ + nr) = C.transpose();
    Kv.bottomLeftCorner(nc_ + nr, nq_) = C;
    DualVector rv = DualVector::Constant(nv, Dual(0.0));
    for (int r = 0; r < nc_; ++r) rv(nq_ + r) = Dual(-phit(r));
    for (int r = 0; r < nr; ++r) rv(nq_ + nc_ + r) = rates_[static_cast<size_t>(r)].value(g);
    qp0 = solveDual(Kv, rv, ns).head(nq_);
    const int n = nq_ + nc_;
    DualMatrix K = Kv.topLeftCorner(n, n);
    DualVector rhs(n);
    DualVector Q(nq_), gam(nc_);
    forces_.generalized(g, q0.data(), qp0.data(), Q.data());
    con_.gamma(g, q0.data(), f0, qp0.data(), t0, gam.data());
    rhs << Q, gam;
    const DualVector sol = solveDual(K, rhs, ns);
    vp0 = sol.head(nq_);
    lambda0 = sol.tail(nc_);
  }

  // Pack [q, v, lambda, mu] (dynamic) or [q] (kinematic); mu(t0) = 0, algebraic rates 0.
  DualVector yd = DualVector::Constant(n_, Dual(0.0)), ypd = DualVector::Constant(n_, Dual(0.0));
  yd.head(nq_) = q0;
  if (analysis_ == Analysis::Kinematic) {
    ypd.head(nq_) = qp0;
  } else {
    yd.segment(nq_, nq_) = qp0;
    yd.segment(2 * nq_, nc_) = lambda0;
    ypd.head(nq_) = qp0;
    ypd.segment(nq_, nq_) = vp0;
  }
  y = yd.unaryExpr([](const Dual& x) { return valueOf(x); });
  yp = ypd.unaryExpr([](const Dual& x) { return valueOf(x); });
  s.assign(static_cast<size_t>(ns), Eigen::VectorXd());
  sp.assign(static_cast<size_t>(ns), Eigen::VectorXd());
  for (int k = 0; k < ns; ++k) {
    s[static_cast<size_t>(k)] = yd.unaryExpr([k](const Dual& x) { return derivOf(x, k); });
    sp[static_cast<size_t>(k)] = ypd.unaryExpr([k](const Dual& x) { return derivOf(x, k); });
  }
}


}  // namespace mechsynth::multibody
