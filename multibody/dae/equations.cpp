// The equations of both analyses (equations.hpp): the layouts, the GGL
// residual and its sensitivity residual; the damped form and the switches
// between forms are in equations_damped.cpp, the initial values of dynamic
// analysis in equations_initial.cpp (kinematic analysis's here: every run's).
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
