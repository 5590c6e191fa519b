// The constraint equations Phi(q, t) = 0 of a model: its elements' rows
// (multibody/elements/: revolute and prismatic joints, angle and linear
// drivers) composed at the row offsets the model assigns them, in absolute
// planar coordinates. Every function visits the elements in one fixed order
// (revolutes, angle drivers, prismatics, linear drivers), so the same code
// fills a dense matrix, a sparse pattern or a matrix-vector product.
#pragma once

#include <type_traits>
#include <vector>

#include "mechsynth/multibody/elements/angle_driver.hpp"
#include "mechsynth/multibody/elements/linear_driver.hpp"
#include "mechsynth/multibody/elements/prismatic_joint.hpp"
#include "mechsynth/multibody/elements/revolute_joint.hpp"

// The composers run once per non-zero of every evaluation: each is compiled
// as one body with its elements and the caller's callback inlined (GCC's
// heuristics otherwise leave the callback a call per non-zero: 3 % of a run).
#if defined(__GNUC__)
#define MECHSYNTH_FLATTEN [[gnu::flatten]]
#else
#define MECHSYNTH_FLATTEN
#endif

namespace mechsynth::multibody {

class Constraints {
 public:
  /// The model's rows less its redundant ones (Model::redundantRows()),
  /// numbered 0 .. nc() - 1 in the model's order; every function below reads
  /// and writes rows in that numbering.
  explicit Constraints(const Model& model);
  /// Every row of the model, the redundant ones too (the build's rank analysis).
  static Constraints allRows(const Model& model);

  /// The rotations of the moving bodies at q, for the functions below.
  template <class S>
  void frames(const S* q, Frames<S>& out) const;

  int nq() const { return nq_; }
  int nc() const { return nc_; }
  /// The model's rows, the redundant ones included.
  int modelRows() const { return nc_all_; }
  /// The model's row of row r.
  int modelRow(int r) const { return model_row_.empty() ? r : model_row_[static_cast<size_t>(r)]; }

  /// Phi(q, t) -> out (nc).
  template <class S>
  void phi(const GeometryT<S>& g, const S* q, const Frames<S>& f, double t, S* out) const {
    written<S>(out, false, [&](S* o) {
      if constexpr (std::is_same_v<S, double>) phiFlat(g, q, f, t, o);
      else phiOf(g, q, f, t, o);
    });
  }
  /// Calls f(row, col, value) for every structural non-zero of Phi_q.
  template <class S, class F>
  void forEachPhiq(const GeometryT<S>& g, const S* q, const Frames<S>& fr, F&& f) const {
    if (model_row_.empty()) {
      if constexpr (std::is_same_v<S, double>) forEachPhiqFlat(g, q, fr, f);
      else forEachPhiqOf(g, q, fr, f);
      return;
    }
    forEachPhiqOf(g, q, fr, compacted(f));
  }
  /// gamma = Phi_q qdd (acceleration right-hand side) -> out (nc).
  template <class S>
  void gamma(const GeometryT<S>& g, const S* q, const Frames<S>& fr, const S* v, double t, S* out) const {
    written<S>(out, false, [&](S* o) {
      if constexpr (std::is_same_v<S, double>) gammaFlat(g, q, fr, v, t, o);
      else gammaOf(g, q, fr, v, t, o);
    });
  }

 private:
  // With redundant rows left out, the elements write the model's rows into
  // a buffer of this thread's, which is then gathered (or added) into out.
  template <class S, class Fill>
  void written(S* out, bool add, Fill&& fill) const {
    if (model_row_.empty()) return fill(out);
    thread_local std::vector<S> all;
    all.assign(static_cast<size_t>(nc_all_), S(0.0));
    fill(all.data());
    for (int k = 0; k < nc_; ++k) {
      const S& v = all[static_cast<size_t>(model_row_[static_cast<size_t>(k)])];
      if (add) out[k] += v;
      else out[k] = v;
    }
  }
  // A vector of the rows (multipliers) in the model's rows, zero at the redundant ones.
  const double* spread(const double* x) const {
    if (model_row_.empty()) return x;
    thread_local std::vector<double> all;
    all.assign(static_cast<size_t>(nc_all_), 0.0);
    for (int k = 0; k < nc_; ++k) all[static_cast<size_t>(model_row_[static_cast<size_t>(k)])] = x[k];
    return all.data();
  }
  // f on the rows, called with the model's (redundant ones skipped).
  template <class F>
  auto compacted(F& f) const {
    return [this, &f](int r, int c, const auto& v) {
      if (const int k = row_[static_cast<size_t>(r)]; k >= 0) f(k, c, v);
    };
  }

  // The bodies, for any scalar; the double ones (every step's) compiled flat,
  // the dual ones (initial values) as they are (flattened, their dual
  // arithmetic makes one function of minutes' compilation under ASan).
  template <class S>
  void phiOf(const GeometryT<S>& g, const S* q, const Frames<S>& f, double t, S* out) const {
    for (const auto& j : rev_) j.phi(g, q, f, out);
    for (const auto& d : drv_) d.phi(g, q, t, out);
    for (const auto& j : pri_) j.phi(g, q, f, out);
    for (const auto& d : lin_) d.phi(g, q, f, t, out);
  }
  template <class S, class F>
  void forEachPhiqOf(const GeometryT<S>& g, const S* q, const Frames<S>& fr, F&& f) const {
    for (const auto& j : rev_) j.forEachPhiq(g, fr, f);
    for (const auto& d : drv_) d.template forEachPhiq<S>(f);
    for (const auto& j : pri_) j.forEachPhiq(g, q, fr, f);
    for (const auto& d : lin_) d.forEachPhiq(g, q, fr, f);
  }
  template <class S>
  void gammaOf(const GeometryT<S>& g, const S* q, const Frames<S>& fr, const S* v, double t, S* out) const {
    for (const auto& j : rev_) j.gamma(g, fr, v, out);
    for (const auto& d : drv_) d.gamma(t, out);
    for (const auto& j : pri_) j.gamma(g, q, fr, v, out);
    for (const auto& d : lin_) d.gamma(g, q, fr, v, t, out);
  }
  MECHSYNTH_FLATTEN void phiFlat(const GeometryT<double>& g, const double* q, const Frames<double>& f, double t,
                                 double* out) const {
    phiOf(g, q, f, t, out);
  }
  template <class F>
  MECHSYNTH_FLATTEN void forEachPhiqFlat(const GeometryT<double>& g, const double* q, const Frames<double>& fr,
                                         F&& f) const {
    forEachPhiqOf(g, q, fr, f);
  }
  MECHSYNTH_FLATTEN void gammaFlat(const GeometryT<double>& g, const double* q, const Frames<double>& fr,
                                   const double* v, double t, double* out) const {
    gammaOf(g, q, fr, v, t, out);
  }

 public:
  /// Phi_t(t) -> out (nc).
  void phiT(double t, double* out) const;
  /// f(row, col, value) for d(Phi_q v)/dq (only angle columns).
  template <class F>
  void forEachPhiqV_q(const GeometryT<double>& g, const double* q, const Frames<double>& fr, const double* v,
                      F&& f) const {
    if (model_row_.empty()) return forEachPhiqV_qFlat(g, q, fr, v, f);
    auto c = compacted(f);
    forEachPhiqV_qFlat(g, q, fr, v, c);
  }
  /// f(row, col, value) for d(Phi_q^T lambda)/dq (only angle rows and columns).
  template <class F>
  void forEachPhiqTL_q(const GeometryT<double>& g, const double* q, const Frames<double>& fr, const double* lambda,
                       F&& f) const {
    forEachPhiqTL_qFlat(g, q, fr, spread(lambda), f);
  }

  /// Derivatives with respect to sensitivity parameter k through the geometry:
  /// Phi_p (nc), (Phi_q v)_p (nc) and (Phi_q^T lambda)_p (nq), each added to out.
  void addPhi_p(const Geometry& g, const double* q, const Frames<double>& fr, int k, double* out) const;
  /// Phi_q dq/dp + Phi_p for all ns sensitivity parameters at once (the
  /// kinematic sensitivity residual), both row by row: dq (nq x ns), in
  /// dq[c ns + k] = d q_c / d p_k; out (nc x ns), overwritten.
  void sensitivityResidual(const Geometry& g, const double* q, const Frames<double>& fr, int ns, const double* dq,
                           double* out) const;
  void addPhiqV_p(const Geometry& g, const double* q, const Frames<double>& fr, const double* v, int k,
                  double* out) const;
  void addPhiqTL_p(const Geometry& g, const double* q, const Frames<double>& fr, const double* lambda, int k,
                   double* out) const;

  /// Where model driver d puts its joint at time t: an angle [rad] or a slide [length].
  double driverPosition(const GeometryT<double>& g, int d, double t) const {
    const auto [linear, k] = driver_slot_[static_cast<size_t>(d)];
    return linear ? lin_[static_cast<size_t>(k)].slide(t) : drv_[static_cast<size_t>(k)].angle(g, t);
  }

  /// The elements; their rows are the model's (modelRow).
  const std::vector<RevoluteConstraint>& revolutes() const { return rev_; }
  const std::vector<AngleDriverConstraint>& drivers() const { return drv_; }  ///< the angle drivers
  const std::vector<PrismaticConstraint>& prismatics() const { return pri_; }
  const std::vector<LinearDriverConstraint>& linearDrivers() const { return lin_; }

 private:
  Constraints(const Model& model, bool all_rows);
  template <class F>
  MECHSYNTH_FLATTEN void forEachPhiqV_qFlat(const GeometryT<double>& g, const double* q, const Frames<double>& fr,
                                            const double* v, F&& f) const {
    for (const auto& j : rev_) j.forEachPhiqV_q(g, fr, v, f);
    for (const auto& j : pri_) j.forEachPhiqV_q(g, q, fr, v, f);
    for (const auto& d : lin_) d.forEachPhiqV_q(g, q, fr, v, f);
  }
  template <class F>
  MECHSYNTH_FLATTEN void forEachPhiqTL_qFlat(const GeometryT<double>& g, const double* q, const Frames<double>& fr,
                                             const double* lambda, F&& f) const {
    for (const auto& j : rev_) j.forEachPhiqTL_q(g, fr, lambda, f);
    for (const auto& j : pri_) j.forEachPhiqTL_q(g, q, fr, lambda, f);
    for (const auto& d : lin_) d.forEachPhiqTL_q(g, q, fr, lambda, f);
  }
  void phiTAll(double t, double* out) const;
  void addPhi_pAll(const Geometry& g, const double* q, const Frames<double>& fr, int k, double* out) const;
  void sensitivityResidualAll(const Geometry& g, const double* q, const Frames<double>& fr, int ns, const double* dq,
                              double* out) const;
  void addPhiqV_pAll(const Geometry& g, const double* q, const Frames<double>& fr, const double* v, int k,
                     double* out) const;

  int nq_ = 0, nc_ = 0, nc_all_ = 0;
  std::vector<int> model_row_;  // row -> the model's; empty: every row, in order
  std::vector<int> row_;        // the model's row -> row, -1 for a redundant one
  std::vector<RevoluteConstraint> rev_;
  std::vector<AngleDriverConstraint> drv_;
  std::vector<PrismaticConstraint> pri_;
  std::vector<LinearDriverConstraint> lin_;
  std::vector<std::pair<bool, int>> driver_slot_;  // model driver -> (linear, its place in drv_ or lin_)
};

template <class S>
void Constraints::frames(const S* q, Frames<S>& out) const {
  using std::cos, std::sin;
  out.resize(static_cast<size_t>(nq_ / 3));
  for (int b = 0; b < nq_ / 3; ++b) out[static_cast<size_t>(b)] = Vec2<S>(cos(q[3 * b + 2]), sin(q[3 * b + 2]));
}

}  // namespace mechsynth::multibody
