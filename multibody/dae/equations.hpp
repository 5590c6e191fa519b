// The DAE F(t, y, y') = 0 that IDAS integrates, its Jacobian
// dF/dy + cj dF/dy', its sensitivity residual F_y s + F_y' s' + F_p, and its
// consistent initial values — plain Eigen, no SUNDIALS (see simulator.hpp
// for the two formulations).
#pragma once

#include <cmath>
#include <optional>
#include <utility>
#include <vector>

#include <Eigen/SparseCore>
#include <Eigen/SparseLU>

#include <Eigen/LU>

#include "mechsynth/multibody/dae/constraints.hpp"
#include "mechsynth/multibody/dae/forces.hpp"
#include "mechsynth/multibody/dae/prescribed.hpp"
#include "mechsynth/multibody/elements/initial_rate.hpp"

namespace mechsynth::multibody {

/// The dynamic equations' form (simulator.hpp). Ggl holds the constraints
/// exactly; its Jacobian is singular where Phi_q loses rank. Damped replaces
/// the two constraint rows by the accelerations' damped least-squares
///   Phi_q v' - gamma + 2 w (Phi_q v + Phi_t) + w^2 Phi - delta lambda = 0,  mu = 0,
/// whose Jacobian stays regular at any rank of Phi_q: at a singular instant
/// the accelerations are the least-squares ones (Gauss's principle) and the
/// multipliers the minimum-norm split, damped by delta; Baumgarte's w pulls
/// the drift back. Away from singularities it differs from Ggl by
/// delta / sigma_min(G)^2, G = Phi_q M^-1 Phi_q^T.
enum class DynamicForm { Ggl, Damped };

/// The per-run state of the equations (Pinocchio's Data, MuJoCo's mjData):
/// the run's geometry, the last full coordinates and the body rotations they
/// hold, and the buffers of each evaluation, sized from the model's
/// coordinates and constraints. Equations itself holds nothing that a call
/// changes, so one may serve several runs, each with its own data.
struct EquationsData {
  EquationsData(int nq, int nc)
      : q_full(static_cast<size_t>(nq)), phi_full(static_cast<size_t>(nc)), scratch(static_cast<size_t>(nq)) {}

  /// The geometry of the current run (must outlive the calls): set by setGeometry.
  const Geometry* geo = nullptr;
  void setGeometry(const Geometry* g) {
    geo = g;
    q_full_t = std::nan("");
    dual_geometry.reset();
  }
  const Geometry& geometry() const { return *geo; }

  std::vector<double> q_full;     // the last full q: prescribed at q_full_t, then y
  double q_full_t = 0.0;
  std::vector<double> phi_full;   // (nc) all rows, before the identities are dropped
  std::vector<double> dq_rows;    // (nq x ns) row by row: dq/dp, for the sensitivity residual
  struct InitialValueBuffers {    // kinematicInitialValues' work, kept from run to run
    Frames<double> frames;
    Eigen::MatrixXd jacobian;
    Eigen::PartialPivLU<Eigen::MatrixXd> lu;
    // Beyond kSparseStart coordinates a dense LU grows as nq^3: sparse LU.
    std::vector<Eigen::Triplet<double>> entries;
    Eigen::SparseMatrix<double> sparse_jacobian;
    Eigen::SparseLU<Eigen::SparseMatrix<double>> sparse_lu;
    Eigen::VectorXd rhs, qdot, x;
  } init;
  std::vector<double> scratch;
  Frames<double> frames;              // body rotations of the current evaluation
  std::vector<double> frame_angles;   // the angles frames holds
  std::vector<double> sens_out;       // (nc x ns) row by row, for the sensitivity residual
  DynamicForm form = DynamicForm::Ggl;  // the form of the run's current part
  double damping = 0.0;    // the damped form's delta [acceleration / force]
  double baumgarte = 0.0;  // its w [1/s]
  std::optional<GeometryT<Dual>> dual_geometry;  // the damped form's sensitivities: gamma's derivatives
};

class Equations {
 public:
  /// eliminate_prescribed: kinematic analysis integrates only the bodies that
  /// no driver prescribes outright (prescribed.hpp).
  explicit Equations(const Model& model, bool eliminate_prescribed = true);

  Analysis analysis() const { return analysis_; }
  /// Number of unknowns. Kinematic analysis integrates only the bodies that
  /// no driver prescribes outright (see prescribed.hpp): y holds their
  /// coordinates, in the order of prescribed().freeCoordinates().
  int size() const { return n_; }
  int nq() const { return nq_; }
  int nc() const { return nc_; }
  const Constraints& constraints() const { return con_; }
  const Forces& forces() const { return forces_; }
  /// 1 for differential unknowns, 0 for algebraic ones.
  Eigen::VectorXd differentialMask() const;
  /// Per unknown: atol_length for a length or a length rate, atol_length /
  /// length_scale for an angle or an angular rate, atol_multipliers for the
  /// multipliers of dynamic analysis.
  Eigen::VectorXd absoluteTolerances(double atol_length, double length_scale, double atol_multipliers) const;

  void residual(EquationsData& d, double t, const double* y, const double* yp, double* F) const;
  /// f(row, col, value) for each structural non-zero of dF/dy + cj dF/dy', in a
  /// fixed order for each form (the damped form's needs y' and leaves out the
  /// second derivatives of gamma: a modified Newton iteration).
  template <class Fn>
  void forEachJacobian(EquationsData& d, double t, const double* y, const double* yp, double cj, Fn&& f) const;
  /// out_k = F_y s_k + F_y' s'_k + F_p_k for k = 0 .. ns-1.
  void sensitivityResidual(EquationsData& d, double t, const double* y, const double* yp, int ns, const double* const* s,
                           const double* const* sp, double* const* out) const;

  /// Kinematic analysis: the prescribed bodies (none for dynamic analysis).
  const PrescribedMotion& prescribed() const { return prescribed_; }
  /// Kinematic analysis: all body coordinates q (nq) at t from the unknowns y;
  /// with yp also their rates qdot, with s_k also dq/dp_k (each may be null).
  void fullCoordinates(EquationsData& d, double t, const double* y, double* q) const;
  void fullRates(EquationsData& d, double t, const double* y, const double* yp, double* qdot) const;
  void fullSensitivity(EquationsData& d, double t, const double* y, int k, const double* s, double* dq) const;
  /// Kinematic analysis: |det Phi_q| / prod_i |row_i| of the integrated
  /// system's Phi_q at (t, y), the measure the dense solver also yields.
  double singularityMeasure(EquationsData& d, double t, const double* y) const;

  /// Dynamic analysis: y's q onto Phi = 0 and v onto Phi_q v + Phi_t = 0 by
  /// the corrections of least kinetic energy (M^-1 Phi_q^T G^-1 r, G = Phi_q
  /// M^-1 Phi_q^T, damped by `damping`), and the ns sensitivities s onto
  /// those equations' derivatives: the GGL form restarts from a state that
  /// holds its constraints, the drift of the damped form removed.
  void projectDynamicState(EquationsData& d, double t, double damping, double* y, int ns, double* const* s) const;

  /// Dynamic analysis: the row of Phi(q, t) that the motion violates most,
  /// relative to the tolerance of its unit (atol_length for a row that
  /// moves a body's origin, atol_length / length_scale for one of angles
  /// alone), and that ratio.
  std::pair<int, double> worstConstraintViolation(EquationsData& d, double t, const double* y, double atol_length,
                                                  double length_scale) const;

  /// Dynamic analysis: y's (and each s_k's) multipliers moved into the
  /// layout of `to` from the other form's (a model without redundant rows:
  /// the same layout), and mu with every algebraic rate in yp set to 0.
  void changeLayout(DynamicForm to, double* y, double* yp) const;

  /// Dynamic analysis: max_r (Phi_q M^-1 Phi_q^T)_rr at y, the scale of the
  /// damped form's delta [acceleration / force].
  double constraintCompliance(EquationsData& d, const double* y) const;

  /// Consistent y(t0), y'(t0) and, for the geometry's sensitivity parameters,
  /// s(t0), s'(t0); for kinematic analysis also y''(t0) (Phi_q q'' = gamma),
  /// from which the simulator sizes its first step (empty for dynamic analysis).
  void initialValues(EquationsData& d, const Model& model, std::span<const double> p, double t0, Eigen::VectorXd& y,
                     Eigen::VectorXd& yp, std::vector<Eigen::VectorXd>& s, std::vector<Eigen::VectorXd>& sp,
                     Eigen::VectorXd& ypp) const;

 private:
  Analysis analysis_;
  int nq_, nc_, n_;
  Constraints con_;
  // Dynamic analysis of a model with redundant rows: the damped form keeps
  // them all (it needs no independent rows), its multipliers in the slots of
  // lambda and mu (2 nc >= every row), the rest held at 0.
  std::optional<Constraints> con_all_;
  const Constraints& dampedConstraints() const { return con_all_ ? *con_all_ : con_; }
  Forces forces_;
  PrescribedMotion prescribed_;
  std::vector<InitialRateRow> rates_;
  /// d.q_full at (t, y) (y itself without prescribed bodies).
  const double* fullQ(EquationsData& d, double t, const double* y) const;
  /// d.frames at q: IDAS evaluates the Jacobian at the point of the residual
  /// before it, so the rotations are often those already there.
  void updateFrames(EquationsData& d, const double* q) const;
  void dampedResidual(EquationsData& d, double t, const double* y, const double* yp, double* F) const;
  template <class Fn>
  void forEachDampedJacobian(EquationsData& d, const double* y, const double* yp, double cj, Fn&& f) const;
  void dampedSensitivityResidual(EquationsData& d, double t, const double* y, const double* yp, int ns,
                                 const double* const* s, const double* const* sp, double* const* out) const;
  void kinematicInitialValues(EquationsData& d, double t0, Eigen::VectorXd& y, Eigen::VectorXd& yp, std::vector<Eigen::VectorXd>& s,
                              std::vector<Eigen::VectorXd>& sp, Eigen::VectorXd& ypp) const;
};

template <class Fn>
void Equations::forEachJacobian(EquationsData& d, double t, const double* y, const double* yp, double cj,
                                Fn&& f) const {
  const auto& g = d.geo->value;
  if (analysis_ == Analysis::Dynamic && d.form == DynamicForm::Damped) return forEachDampedJacobian(d, y, yp, cj, f);
  if (analysis_ == Analysis::Kinematic) {
    const double* qf = fullQ(d, t, y);
    updateFrames(d, qf);
    if (prescribed_.empty()) return con_.forEachPhiq(g, qf, d.frames, f);
    const int* row = prescribed_.reducedRow().data();
    const int* col = prescribed_.reducedCoordinate().data();
    con_.forEachPhiq(g, qf, d.frames, [&](int r, int c, double v) {
      if (row[r] >= 0 && col[c] >= 0) f(row[r], col[c], v);
    });
    return;
  }
  updateFrames(d, y);
  const double* q = y;
  const double* v = y + nq_;
  const double* lambda = y + 2 * nq_;
  const double* mu = y + 2 * nq_ + nc_;
  const int iv = nq_, il = 2 * nq_, im = 2 * nq_ + nc_;
  const Eigen::VectorXd& M = g.mass;
  for (int k = 0; k < nq_; ++k) {
    f(k, k, cj);
    f(k, iv + k, -1.0);
    f(iv + k, iv + k, cj * M(k));
  }
  con_.forEachPhiq(g, q, d.frames, [&](int r, int c, double val) {
    f(c, im + r, -val);      // -Phi_q^T mu
    f(iv + c, il + r, val);  // Phi_q^T lambda
    f(il + r, iv + c, val);  // Phi_q v
    f(im + r, c, val);       // Phi
  });
  con_.forEachPhiqTL_q(g, q, d.frames, mu, [&](int r, int c, double val) { f(r, c, -val); });
  con_.forEachPhiqTL_q(g, q, d.frames, lambda, [&](int r, int c, double val) { f(iv + r, c, val); });
  con_.forEachPhiqV_q(g, q, d.frames, v, [&](int r, int c, double val) { f(il + r, c, val); });
  forces_.forEachJacobian(g, q, v, [&](int r, int c, double val) { f(iv + r, c, -val); });
}

template <class Fn>
void Equations::forEachDampedJacobian(EquationsData& d, const double* y, const double* yp, double cj, Fn&& f) const {
  const auto& g = d.geo->value;
  const Constraints& dc = dampedConstraints();
  const int ncd = dc.nc();
  updateFrames(d, y);
  const double* q = y;
  const double* v = y + nq_;
  const double* lambda = y + 2 * nq_;
  const double* vp = yp + nq_;
  const int iv = nq_, il = 2 * nq_;
  const double w = d.baumgarte;
  const Eigen::VectorXd& M = g.mass;
  for (int k = 0; k < nq_; ++k) {
    f(k, k, cj);
    f(k, iv + k, -1.0);
    f(iv + k, iv + k, cj * M(k));
  }
  dc.forEachPhiq(g, q, d.frames, [&](int r, int c, double val) {
    f(iv + c, il + r, val);                  // Phi_q^T lambda
    f(il + r, iv + c, (cj + 2 * w) * val);   // Phi_q v' + 2 w Phi_q v
    f(il + r, c, w * w * val);               // w^2 Phi
  });
  for (int r = 0; r < ncd; ++r) f(il + r, il + r, -d.damping);
  for (int i = il + ncd; i < n_; ++i) f(i, i, 1.0);
  dc.forEachPhiqTL_q(g, q, d.frames, lambda, [&](int r, int c, double val) { f(iv + r, c, val); });
  dc.forEachPhiqV_q(g, q, d.frames, vp, [&](int r, int c, double val) { f(il + r, c, val); });
  dc.forEachPhiqV_q(g, q, d.frames, v, [&](int r, int c, double val) { f(il + r, c, 2 * w * val); });
  forces_.forEachJacobian(g, q, v, [&](int r, int c, double val) { f(iv + r, c, -val); });
}

}  // namespace mechsynth::multibody
