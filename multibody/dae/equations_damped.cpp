// The damped least-squares form of dynamic analysis (equations.hpp): its
// residual and sensitivity residual, the projection and change of layout
// between the forms, and the constraint violation that ends a passage.
#include "mechsynth/multibody/dae/equations.hpp"

#include <algorithm>

#include <Eigen/Dense>
#include <Eigen/SparseCholesky>

#include "mechsynth/multibody/dae/dof.hpp"
#include "mechsynth/common/errors.hpp"

namespace mechsynth::multibody {

void Equations::projectDynamicState(EquationsData& d, double t, double damping, double* y, int ns,
                                    double* const* s) const {
  const Geometry& geo = *d.geo;
  const auto& g = geo.value;
  const Eigen::VectorXd& M = g.mass;
  double* q = y;
  double* v = y + nq_;
  std::vector<Eigen::Triplet<double>> entries;
  Eigen::SparseMatrix<double> J(nc_, nq_);
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt;
  auto factor = [&] {
    updateFrames(d, q);
    entries.clear();
    con_.forEachPhiq(g, q, d.frames, [&](int r, int c, double val) { entries.emplace_back(r, c, val); });
    J.setFromTriplets(entries.begin(), entries.end());
    Eigen::SparseMatrix<double> G = J * M.cwiseInverse().asDiagonal() * J.transpose();
    for (int r = 0; r < nc_; ++r) G.coeffRef(r, r) += damping;
    ldlt.compute(G);
    if (ldlt.info() != Eigen::Success) throw common::NumericalFailure("projecting onto the constraints: G is not positive");
  };
  // x -= M^-1 J^T G^-1 r
  auto correct = [&](double* x, const Eigen::VectorXd& r) {
    const Eigen::VectorXd dx = M.cwiseInverse().asDiagonal() * (J.transpose() * ldlt.solve(r));
    for (int i = 0; i < nq_; ++i) x[i] -= dx(i);
  };
  Eigen::VectorXd r(nc_);
  for (int it = 0; it < 3; ++it) {  // Newton's method on Phi(q) = 0: one iteration from a drift of 1e-11
    factor();
    con_.phi(g, q, d.frames, t, r.data());
    correct(q, r);
  }
  factor();
  con_.phiT(t, r.data());
  r += J * Eigen::Map<const Eigen::VectorXd>(v, nq_);
  correct(v, r);
  for (int k = 0; k < ns; ++k) {
    double* sq = s[k];
    double* sv = s[k] + nq_;
    r = J * Eigen::Map<const Eigen::VectorXd>(sq, nq_);
    con_.addPhi_p(geo, q, d.frames, k, r.data());
    correct(sq, r);
    r = J * Eigen::Map<const Eigen::VectorXd>(sv, nq_);
    con_.forEachPhiqV_q(g, q, d.frames, v, [&](int row, int c, double val) { r(row) += val * sq[c]; });
    con_.addPhiqV_p(geo, q, d.frames, v, k, r.data());
    correct(sv, r);
  }
}

std::pair<int, double> Equations::worstConstraintViolation(EquationsData& d, double t, const double* y,
                                                           double atol_length, double length_scale) const {
  const Constraints& dc = dampedConstraints();  // every row: the redundant ones must hold too
  const int ncd = dc.nc();
  updateFrames(d, y);
  std::vector<double> phi(static_cast<size_t>(ncd));
  dc.phi(d.geo->value, y, d.frames, t, phi.data());
  const std::vector<char> length_row = lengthRows(dc, d.geo->value, y);
  std::pair<int, double> worst{-1, 0.0};
  for (int r = 0; r < ncd; ++r) {
    const double tol = length_row[static_cast<size_t>(r)] ? atol_length : atol_length / length_scale;
    const double ratio = std::abs(phi[static_cast<size_t>(r)]) / tol;
    if (ratio > worst.second) worst = {dc.modelRow(r), ratio};
  }
  return worst;
}

void Equations::changeLayout(DynamicForm to, double* y, double* yp) const {
  const int il = 2 * nq_;
  if (con_all_) {
    std::vector<double> kept(y + il, y + il + nc_), all(y + il, y + il + con_all_->nc());
    std::fill(y + il, y + n_, 0.0);
    for (int k = 0; k < nc_; ++k)
      if (to == DynamicForm::Damped) y[il + con_.modelRow(k)] = kept[static_cast<size_t>(k)];
      else y[il + k] = all[static_cast<size_t>(con_.modelRow(k))];
  }
  std::fill(y + il + (to == DynamicForm::Damped ? dampedConstraints().nc() : nc_), y + n_, 0.0);  // mu
  if (yp) std::fill(yp + il, yp + n_, 0.0);
}

double Equations::constraintCompliance(EquationsData& d, const double* y) const {
  const Constraints& dc = dampedConstraints();
  const int ncd = dc.nc();
  updateFrames(d, y);
  std::vector<double> row(static_cast<size_t>(ncd), 0.0);
  const Eigen::VectorXd& M = d.geo->value.mass;
  dc.forEachPhiq(d.geo->value, y, d.frames, [&](int r, int c, double v) { row[static_cast<size_t>(r)] += v * v / M(c); });
  return row.empty() ? 0.0 : *std::max_element(row.begin(), row.end());
}

void Equations::dampedResidual(EquationsData& d, double t, const double* y, const double* yp, double* F) const {
  const auto& g = d.geo->value;
  const Constraints& dc = dampedConstraints();
  const int ncd = dc.nc();
  updateFrames(d, y);
  const double* q = y;
  const double* v = y + nq_;
  const double* lambda = y + 2 * nq_;
  const double* vp = yp + nq_;
  double* Fq = F;
  double* Fv = F + nq_;
  double* Fl = F + 2 * nq_;
  const double w = d.baumgarte;
  const Eigen::VectorXd& M = g.mass;
  forces_.generalized(g, q, v, Fv);  // Fv = Q for now
  for (int k = 0; k < nq_; ++k) {
    Fq[k] = yp[k] - v[k];
    Fv[k] = M(k) * vp[k] - Fv[k];
  }
  // Fl = 2 w (Phi_q v + Phi_t) + w^2 Phi + Phi_q v' - gamma - delta lambda
  auto& rate = d.scratch;
  rate.resize(static_cast<size_t>(std::max(nq_, ncd)));
  dc.phiT(t, rate.data());
  dc.forEachPhiq(g, q, d.frames, [&](int r, int c, double val) {
    Fv[c] += val * lambda[r];
    rate[static_cast<size_t>(r)] += val * v[c];
  });
  dc.phi(g, q, d.frames, t, Fl);
  for (int r = 0; r < ncd; ++r) Fl[r] = 2 * w * rate[static_cast<size_t>(r)] + w * w * Fl[r];
  dc.forEachPhiq(g, q, d.frames, [&](int r, int c, double val) { Fl[r] += val * vp[c]; });
  dc.gamma(g, q, d.frames, v, t, rate.data());
  for (int r = 0; r < ncd; ++r) Fl[r] -= rate[static_cast<size_t>(r)] + d.damping * lambda[r];
  for (int i = 2 * nq_ + ncd; i < n_; ++i) F[i] = y[i];  // mu (and its slots that hold no multiplier) at 0
}

// The q and v rows as in the GGL form (through the damped Jacobian, whose
// rows there are exact); the damped rows' derivative in direction
// (s, s', e_k) adds gamma's, taken in dual numbers of the geometry's derivatives.
void Equations::dampedSensitivityResidual(EquationsData& d, double t, const double* y, const double* yp, int ns,
                                          const double* const* s, const double* const* sp, double* const* out) const {
  const Geometry& geo = *d.geo;
  const auto& g = geo.value;
  const Constraints& dc = dampedConstraints();
  const int ncd = dc.nc();
  const double* q = y;
  const double* v = y + nq_;
  const double* lambda = y + 2 * nq_;
  const double* vp = yp + nq_;
  const int il = 2 * nq_;
  const double w = d.baumgarte;
  for (int k = 0; k < ns; ++k) std::fill_n(out[k], n_, 0.0);
  forEachDampedJacobian(d, y, yp, 0.0, [&](int r, int c, double val) {
    if (r < il)
      for (int k = 0; k < ns; ++k) out[k][r] += val * s[k][c];
  });
  const Eigen::VectorXd& M = g.mass;
  auto& tmp = d.scratch;
  for (int k = 0; k < ns; ++k) {
    double* o = out[k];
    for (int i = 0; i < nq_; ++i) {
      o[i] += sp[k][i];
      o[nq_ + i] += M(i) * sp[k][nq_ + i] + geo.mass_p(i, k) * yp[nq_ + i];
    }
    tmp.assign(static_cast<size_t>(nq_), 0.0);
    dc.addPhiqTL_p(geo, q, d.frames, lambda, k, tmp.data());
    for (int i = 0; i < nq_; ++i) o[nq_ + i] += tmp[static_cast<size_t>(i)];
    std::fill(tmp.begin(), tmp.end(), 0.0);
    forces_.addQ_p(geo, q, v, k, tmp.data());
    for (int i = 0; i < nq_; ++i) o[nq_ + i] -= tmp[static_cast<size_t>(i)];
    // damped rows: d(Phi_q v')  + 2 w d(Phi_q v) + w^2 dPhi - delta s_lambda, less dgamma below
    double* ol = o + il;
    dc.forEachPhiq(g, q, d.frames, [&](int r, int c, double val) {
      ol[r] += val * (sp[k][nq_ + c] + 2 * w * s[k][nq_ + c] + w * w * s[k][c]);
    });
    dc.forEachPhiqV_q(g, q, d.frames, vp, [&](int r, int c, double val) { ol[r] += val * s[k][c]; });
    dc.forEachPhiqV_q(g, q, d.frames, v, [&](int r, int c, double val) { ol[r] += 2 * w * val * s[k][c]; });
    dc.addPhiqV_p(geo, q, d.frames, vp, k, ol);
    tmp.assign(static_cast<size_t>(ncd), 0.0);
    dc.addPhiqV_p(geo, q, d.frames, v, k, tmp.data());
    for (int r = 0; r < ncd; ++r) ol[r] += 2 * w * tmp[static_cast<size_t>(r)];
    std::fill(tmp.begin(), tmp.end(), 0.0);
    dc.addPhi_p(geo, q, d.frames, k, tmp.data());
    for (int r = 0; r < ncd; ++r) ol[r] += w * w * tmp[static_cast<size_t>(r)] - d.damping * s[k][il + r];
    for (int i = il + ncd; i < n_; ++i) o[i] = s[k][i];
  }
  // gamma(q + e s_q, v + e s_v; p + e e_k) in dual numbers, every k at once
  if (!d.dual_geometry) d.dual_geometry = dualGeometry(geo);
  std::vector<Dual> qd(static_cast<size_t>(nq_)), vd(static_cast<size_t>(nq_)), gam(static_cast<size_t>(ncd));
  for (int i = 0; i < nq_; ++i) {
    Eigen::VectorXd dq(ns), dv(ns);
    for (int k = 0; k < ns; ++k) dq(k) = s[k][i], dv(k) = s[k][nq_ + i];
    qd[static_cast<size_t>(i)] = Dual(q[i], dq);
    vd[static_cast<size_t>(i)] = Dual(v[i], dv);
  }
  Frames<Dual> fd;
  dc.frames(qd.data(), fd);
  dc.gamma(*d.dual_geometry, qd.data(), fd, vd.data(), t, gam.data());
  for (int r = 0; r < ncd; ++r) {
    const Eigen::VectorXd& dg = gam[static_cast<size_t>(r)].derivatives();  // empty for a constant
    for (int k = 0; k < static_cast<int>(dg.size()); ++k) out[k][il + r] -= dg(k);
  }
}

}  // namespace mechsynth::multibody
