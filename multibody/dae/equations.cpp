#include "mechsynth/multibody/dae/equations.hpp"

#include <algorithm>

#include <Eigen/Dense>
#include <Eigen/SparseCholesky>

#include "mechsynth/multibody/dae/dof.hpp"
#include "mechsynth/common/errors.hpp"

namespace mechsynth::multibody {

Equations::Equations(const Model& model, bool eliminate_prescribed)
    : analysis_(model.analysis()),
      nq_(model.nq()),
      nc_(model.nc() - static_cast<int>(model.redundantRows().size())),  // Constraints' rows
      n_(model.analysis() == Analysis::Kinematic ? model.nq() : 2 * model.nq() + 2 * nc_),
      con_(model),
      forces_(model),
      prescribed_(model.analysis() == Analysis::Kinematic && eliminate_prescribed ? PrescribedMotion(con_)
                                                                                  : PrescribedMotion()) {
  if (!prescribed_.empty()) n_ = prescribed_.nfree();
  if (analysis_ == Analysis::Dynamic && !model.redundantRows().empty()) con_all_.emplace(Constraints::allRows(model));
  for (size_t k = 0; k < model.initialRates().size(); ++k)
    rates_.emplace_back(model, model.initialRates()[k], static_cast<int>(k));
}

Eigen::VectorXd Equations::differentialMask() const {
  Eigen::VectorXd id = Eigen::VectorXd::Zero(n_);
  if (analysis_ == Analysis::Dynamic) id.head(2 * nq_).setOnes();
  return id;
}

Eigen::VectorXd Equations::absoluteTolerances(double atol_length, double length_scale, double atol_multipliers) const {
  Eigen::VectorXd atol = Eigen::VectorXd::Constant(n_, atol_multipliers);
  const int* free = analysis_ == Analysis::Kinematic && !prescribed_.empty() ? prescribed_.freeCoordinates().data()
                                                                             : nullptr;
  const int nbody = analysis_ == Analysis::Kinematic ? n_ : 2 * nq_;  // q, and v for dynamic analysis
  for (int i = 0; i < nbody; ++i) {
    const int coordinate = (free ? free[i] : i) % nq_;
    atol(i) = coordinate % 3 == 2 ? atol_length / length_scale : atol_length;
  }
  return atol;
}

void Equations::updateFrames(EquationsData& d, const double* q) const {
  const auto nb = static_cast<size_t>(nq_ / 3);
  if (d.frame_angles.size() != nb) {
    con_.frames(q, d.frames);
    d.frame_angles.resize(nb);
    for (size_t b = 0; b < nb; ++b) d.frame_angles[b] = q[3 * b + 2];
    return;
  }
  for (size_t b = 0; b < nb; ++b)  // only the rotations that changed
    if (d.frame_angles[b] != q[3 * b + 2]) {
      d.frame_angles[b] = q[3 * b + 2];
      d.frames[b] = Vec2<double>(std::cos(q[3 * b + 2]), std::sin(q[3 * b + 2]));
    }
}

const double* Equations::fullQ(EquationsData& d, double t, const double* y) const {
  if (prescribed_.empty()) return y;
  d.q_full.resize(static_cast<size_t>(nq_));
  if (!(t == d.q_full_t)) {  // the prescribed bodies depend on t alone
    const auto nb = static_cast<size_t>(nq_ / 3);
    if (d.frame_angles.size() != nb) d.frames.resize(nb), d.frame_angles.assign(nb, std::nan(""));
    // their rotations too: updateFrames then finds them current
    prescribed_.positions(d.geo->value, t, d.q_full.data(), nullptr, d.frames);
    for (size_t b = 0; b < nb; ++b)
      if (prescribed_.reducedCoordinate()[3 * b] < 0) d.frame_angles[b] = d.q_full[3 * b + 2];
    d.q_full_t = t;
  }
  const int* free = prescribed_.freeCoordinates().data();
  for (int i = 0; i < n_; ++i) d.q_full[static_cast<size_t>(free[i])] = y[i];
  return d.q_full.data();
}

void Equations::fullCoordinates(EquationsData& d, double t, const double* y, double* q) const {
  std::copy_n(fullQ(d, t, y), nq_, q);
}

void Equations::fullRates(EquationsData& d, double t, const double* y, const double* yp, double* qdot) const {
  if (prescribed_.empty()) return (void)std::copy_n(yp, nq_, qdot);
  const double* qf = fullQ(d, t, y);
  std::vector<double>& q = d.scratch;
  q.assign(qf, qf + nq_);
  Frames<double> fr(static_cast<size_t>(nq_ / 3));
  prescribed_.positions(d.geo->value, t, q.data(), qdot, fr);
  const int* free = prescribed_.freeCoordinates().data();
  for (int i = 0; i < n_; ++i) qdot[free[i]] = yp[i];
}

void Equations::fullSensitivity(EquationsData& d, double t, const double* y, int k, const double* s, double* dq) const {
  if (prescribed_.empty()) return (void)std::copy_n(s, nq_, dq);
  updateFrames(d, fullQ(d, t, y));
  prescribed_.sensitivity(*d.geo, d.frames, k, dq);
  const int* free = prescribed_.freeCoordinates().data();
  for (int i = 0; i < n_; ++i) dq[free[i]] = s[i];
}

double Equations::singularityMeasure(EquationsData& d, double t, const double* y) const {
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(n_, n_);
  forEachJacobian(d, t, y, nullptr, 0.0, [&](int r, int c, double v) { J(r, c) += v; });
  return std::abs(normalisedDeterminant(std::move(J)));
}

void Equations::residual(EquationsData& d, double t, const double* y, const double* yp, double* F) const {
  const auto& g = d.geo->value;
  if (analysis_ == Analysis::Kinematic) {
    const double* q = fullQ(d, t, y);
    updateFrames(d, q);
    if (prescribed_.empty()) return con_.phi(g, q, d.frames, t, F);
    d.phi_full.resize(static_cast<size_t>(nc_));
    con_.phi(g, q, d.frames, t, d.phi_full.data());
    const int* kept = prescribed_.keptRows().data();
    for (int i = 0; i < n_; ++i) F[i] = d.phi_full[static_cast<size_t>(kept[i])];
    return;
  }
  if (d.form == DynamicForm::Damped) return dampedResidual(d, t, y, yp, F);
  updateFrames(d, y);
  const double* q = y;
  const double* v = y + nq_;
  const double* lambda = y + 2 * nq_;
  const double* mu = y + 2 * nq_ + nc_;
  double* Fq = F;
  double* Fv = F + nq_;
  double* Fl = F + 2 * nq_;
  double* Fm = F + 2 * nq_ + nc_;
  const Eigen::VectorXd& M = g.mass;
  forces_.generalized(g, q, v, Fv);  // Fv = Q for now
  for (int k = 0; k < nq_; ++k) {
    Fq[k] = yp[k] - v[k];
    Fv[k] = M(k) * yp[nq_ + k] - Fv[k];
  }
  con_.phiT(t, Fl);
  con_.forEachPhiq(g, q, d.frames, [&](int r, int c, double val) {
    Fq[c] -= val * mu[r];
    Fv[c] += val * lambda[r];
    Fl[r] += val * v[c];
  });
  con_.phi(g, q, d.frames, t, Fm);
}

void Equations::sensitivityResidual(EquationsData& d, double t, const double* y, const double* yp, int ns, const double* const* s,
                                    const double* const* sp, double* const* out) const {
  const Geometry& geo = *d.geo;
  if (analysis_ == Analysis::Kinematic) {
    // Phi_q dq/dp + Phi_p for all ns parameters in one pass over the joints
    // (constraints.hpp), with dq/dp gathered coordinate by coordinate (nq x
    // ns): the integrated bodies' from s, the prescribed ones' closed form.
    const double* qf = fullQ(d, t, y);
    updateFrames(d, qf);
    const auto m = static_cast<size_t>(ns);
    const auto nq = static_cast<size_t>(nq_);
    d.dq_rows.resize(nq * m);
    const int* col = prescribed_.empty() ? nullptr : prescribed_.reducedCoordinate().data();
    if (col) {
      d.scratch.assign(nq, 0.0);
      for (size_t k = 0; k < m; ++k) {
        prescribed_.sensitivity(geo, d.frames, static_cast<int>(k), d.scratch.data());
        for (size_t c = 0; c < nq; ++c)
          if (col[c] < 0) d.dq_rows[c * m + k] = d.scratch[c];
      }
    }
    for (size_t c = 0; c < nq; ++c) {
      const int yc = col ? col[c] : static_cast<int>(c);
      if (yc >= 0)
        for (size_t k = 0; k < m; ++k) d.dq_rows[c * m + k] = s[k][yc];
    }
    d.sens_out.resize(static_cast<size_t>(nc_) * m);
    con_.sensitivityResidual(geo, qf, d.frames, ns, d.dq_rows.data(), d.sens_out.data());
    const int* kept = col ? prescribed_.keptRows().data() : nullptr;
    for (size_t k = 0; k < m; ++k)
      for (int i = 0; i < n_; ++i) out[k][i] = d.sens_out[static_cast<size_t>(kept ? kept[i] : i) * m + k];
    return;
  }
  if (d.form == DynamicForm::Damped) return dampedSensitivityResidual(d, t, y, yp, ns, s, sp, out);
  for (int k = 0; k < ns; ++k) std::fill_n(out[k], n_, 0.0);
  // F_y s for every k in one pass over the Jacobian (cj = 0 drops nothing but the y' part); sets d.frames
  forEachJacobian(d, t, y, yp, 0.0, [&](int r, int c, double v) {
    for (int k = 0; k < ns; ++k) out[k][r] += v * s[k][c];
  });
  const Eigen::VectorXd& M = geo.value.mass;
  for (int k = 0; k < ns; ++k) {
    double* o = out[k];
    const double* q = y;
    const double* v = y + nq_;
    const double* lambda = y + 2 * nq_;
    const double* mu = y + 2 * nq_ + nc_;
    for (int i = 0; i < nq_; ++i) {
      o[i] += sp[k][i];                   // F_y' s': q' part
      o[nq_ + i] += M(i) * sp[k][nq_ + i] + geo.mass_p(i, k) * yp[nq_ + i];  // M v' part, and dM/dp v'
    }
    // F_p through the geometry.
    auto& tmp = d.scratch;
    tmp.assign(static_cast<size_t>(nq_), 0.0);
    con_.addPhiqTL_p(geo, q, d.frames, mu, k, tmp.data());
    for (int i = 0; i < nq_; ++i) o[i] -= tmp[static_cast<size_t>(i)];
    std::fill(tmp.begin(), tmp.end(), 0.0);
    con_.addPhiqTL_p(geo, q, d.frames, lambda, k, tmp.data());
    for (int i = 0; i < nq_; ++i) o[nq_ + i] += tmp[static_cast<size_t>(i)];
    std::fill(tmp.begin(), tmp.end(), 0.0);
    forces_.addQ_p(geo, q, v, k, tmp.data());
    for (int i = 0; i < nq_; ++i) o[nq_ + i] -= tmp[static_cast<size_t>(i)];
    con_.addPhiqV_p(geo, q, d.frames, v, k, o + 2 * nq_);
    con_.addPhi_p(geo, q, d.frames, k, o + 2 * nq_ + nc_);
  }
}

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

// Kinematic analysis in plain numbers: the geometry already holds q0 and
// dq0/dp, and differentiating Phi_q q' + Phi_t = 0 (Phi_t does not depend on
// p) gives Phi_q s' = -((Phi_q q')_q s + (Phi_q q')_p).
void Equations::kinematicInitialValues(EquationsData& d, double t0, Eigen::VectorXd& y, Eigen::VectorXd& yp,
                                       std::vector<Eigen::VectorXd>& s, std::vector<Eigen::VectorXd>& sp,
                                       Eigen::VectorXd& ypp) const {
  // Every run starts here: the work is done in the full coordinates, in
  // buffers kept from the run before; the unknowns' part of the full solution
  // solves the reduced system.
  const Geometry& geo = *d.geo;
  const auto& g = geo.value;
  auto& in = d.init;
  con_.frames(g.q0.data(), in.frames);
  // Of full rank: the run checks it first. Small models keep the dense LU
  // (their results are its rounding); large ones factor the sparse Phi_q.
  constexpr int kSparseStart = 60;
  const bool sparse = nq_ > kSparseStart;
  if (sparse) {
    in.entries.clear();
    con_.forEachPhiq(g, g.q0.data(), in.frames, [&](int r, int c, double v) { in.entries.emplace_back(r, c, v); });
    in.sparse_jacobian.resize(nc_, nq_);
    in.sparse_jacobian.setFromTriplets(in.entries.begin(), in.entries.end());
    in.sparse_lu.compute(in.sparse_jacobian);
  } else {
    in.jacobian.setZero(nc_, nq_);
    con_.forEachPhiq(g, g.q0.data(), in.frames, [&](int r, int c, double v) { in.jacobian(r, c) += v; });
    in.lu.compute(in.jacobian);
  }
  auto solve = [&](const Eigen::VectorXd& b, Eigen::VectorXd& x) {
    if (sparse) x = in.sparse_lu.solve(b);
    else x = in.lu.solve(b);
  };
  const int* free = prescribed_.empty() ? nullptr : prescribed_.freeCoordinates().data();
  auto store = [&](const auto& full, Eigen::VectorXd& out) {
    out.resize(n_);
    for (int i = 0; i < n_; ++i) out(i) = full(free ? free[i] : i);
  };
  store(g.q0, y);
  in.rhs.resize(nc_);
  con_.phiT(t0, in.rhs.data());
  in.rhs = -in.rhs;
  solve(in.rhs, in.qdot);
  store(in.qdot, yp);
  con_.gamma(g, g.q0.data(), in.frames, in.qdot.data(), t0, in.rhs.data());
  solve(in.rhs, in.x);
  store(in.x, ypp);
  const int ns = geo.ns();
  s.resize(static_cast<size_t>(ns));
  sp.resize(static_cast<size_t>(ns));
  for (int k = 0; k < ns; ++k) {
    in.rhs.setZero();
    con_.forEachPhiqV_q(g, g.q0.data(), in.frames, in.qdot.data(),
                        [&](int r, int c, double v) { in.rhs(r) += v * geo.q0_p(c, k); });
    con_.addPhiqV_p(geo, g.q0.data(), in.frames, in.qdot.data(), k, in.rhs.data());
    in.rhs = -in.rhs;
    solve(in.rhs, in.x);
    store(geo.q0_p.col(k), s[static_cast<size_t>(k)]);
    store(in.x, sp[static_cast<size_t>(k)]);
  }
}

}  // namespace mechsynth::multibody
