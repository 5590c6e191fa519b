// The constraint equations Phi(q, t) = 0 of a model: its elements' rows
// (multibody/elements/, each with the signatures of constraint_element.hpp)
// composed at the row offsets the model assigns them, in absolute planar
// coordinates. Every function is one fold over ConstraintElements, in its
// order, so the same code fills a dense matrix, a sparse pattern or a
// matrix-vector product.
#pragma once

#include <tuple>
#include <type_traits>
#include <vector>

#include "mechsynth/multibody/elements/angle_driver.hpp"
#include "mechsynth/multibody/elements/gear_pair.hpp"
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

/// Every constraint element kind: the joints' (ElementOf each of
/// JointKinds) and the drivers'. Sums over elements (a column of Phi_q^T mu)
/// run in this order, so a new kind goes before the linear drivers, where it
/// leaves every existing model's results as they are.
using ConstraintElements = std::tuple<RevoluteConstraint, AngleDriverConstraint, PrismaticConstraint, GearConstraint,
                                      LinearDriverConstraint>;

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
    forEachElement([&](const auto& e) { e.phi(g, q, f, t, out); });
  }
  template <class S, class F>
  void forEachPhiqOf(const GeometryT<S>& g, const S* q, const Frames<S>& fr, F&& f) const {
    forEachElement([&](const auto& e) { e.forEachPhiq(g, q, fr, f); });
  }
  template <class S>
  void gammaOf(const GeometryT<S>& g, const S* q, const Frames<S>& fr, const S* v, double t, S* out) const {
    forEachElement([&](const auto& e) { e.gamma(g, q, fr, v, t, out); });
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
    return linear ? linearDrivers()[static_cast<size_t>(k)].slide(t) : drivers()[static_cast<size_t>(k)].angle(g, t);
  }

  /// The elements of kind E (ConstraintElements); their rows are the model's (modelRow).
  template <class E>
  const std::vector<E>& elements() const { return std::get<std::vector<E>>(elements_); }
  const std::vector<RevoluteConstraint>& revolutes() const { return elements<RevoluteConstraint>(); }
  const std::vector<AngleDriverConstraint>& drivers() const { return elements<AngleDriverConstraint>(); }
  const std::vector<PrismaticConstraint>& prismatics() const { return elements<PrismaticConstraint>(); }
  const std::vector<LinearDriverConstraint>& linearDrivers() const { return elements<LinearDriverConstraint>(); }

  /// f(element) for every element, kind by kind in ConstraintElements' order.
  template <class F>
  void forEachElement(F&& f) const {
    std::apply([&](const auto&... kind) { (forEachOf(kind, f), ...); }, elements_);
  }

 private:
  template <class V, class F>
  static void forEachOf(const V& elements, F& f) {
    for (const auto& e : elements) f(e);
  }
  template <class... E>
  static std::tuple<std::vector<E>...> vectorsOf(std::tuple<E...>*);
  using ElementVectors = decltype(vectorsOf(static_cast<ConstraintElements*>(nullptr)));

  Constraints(const Model& model, bool all_rows);
  template <class F>
  MECHSYNTH_FLATTEN void forEachPhiqV_qFlat(const GeometryT<double>& g, const double* q, const Frames<double>& fr,
                                            const double* v, F&& f) const {
    forEachElement([&](const auto& e) { e.forEachPhiqV_q(g, q, fr, v, f); });
  }
  template <class F>
  MECHSYNTH_FLATTEN void forEachPhiqTL_qFlat(const GeometryT<double>& g, const double* q, const Frames<double>& fr,
                                             const double* lambda, F&& f) const {
    forEachElement([&](const auto& e) { e.forEachPhiqTL_q(g, q, fr, lambda, f); });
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
  ElementVectors elements_;
  std::vector<std::pair<bool, int>> driver_slot_;  // model driver -> (linear, its place among the angle or linear drivers)
};

template <class S>
void Constraints::frames(const S* q, Frames<S>& out) const {
  using std::cos, std::sin;
  out.resize(static_cast<size_t>(nq_ / 3));
  for (int b = 0; b < nq_ / 3; ++b) out[static_cast<size_t>(b)] = Vec2<S>(cos(q[3 * b + 2]), sin(q[3 * b + 2]));
}

}  // namespace mechsynth::multibody
