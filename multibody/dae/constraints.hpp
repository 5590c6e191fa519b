// The constraint equations Phi(q, t) = 0 of a model: its elements' rows
// (multibody/elements/: revolute and prismatic joints, angle and linear
// drivers) composed at the row offsets the model assigns them, in absolute
// planar coordinates. Every function visits the elements in one fixed order
// (revolutes, angle drivers, prismatics, linear drivers), so the same code
// fills a dense matrix, a sparse pattern or a matrix-vector product.
#pragma once

#include <type_traits>
#include <vector>

#include "multibody/elements/angle_driver.hpp"
#include "multibody/elements/linear_driver.hpp"
#include "multibody/elements/prismatic_joint.hpp"
#include "multibody/elements/revolute_joint.hpp"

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
  explicit Constraints(const Model& model);

  /// The rotations of the moving bodies at q, for the functions below.
  template <class S>
  void frames(const S* q, Frames<S>& out) const;

  int nq() const { return nq_; }
  int nc() const { return nc_; }

  /// Phi(q, t) -> out (nc).
  template <class S>
  void phi(const GeometryT<S>& g, const S* q, const Frames<S>& f, double t, S* out) const {
    if constexpr (std::is_same_v<S, double>) phiFlat(g, q, f, t, out);
    else phiOf(g, q, f, t, out);
  }
  /// Calls f(row, col, value) for every structural non-zero of Phi_q.
  template <class S, class F>
  void forEachPhiq(const GeometryT<S>& g, const S* q, const Frames<S>& fr, F&& f) const {
    if constexpr (std::is_same_v<S, double>) forEachPhiqFlat(g, q, fr, f);
    else forEachPhiqOf(g, q, fr, f);
  }
  /// gamma = Phi_q qdd (acceleration right-hand side) -> out (nc).
  template <class S>
  void gamma(const GeometryT<S>& g, const S* q, const Frames<S>& fr, const S* v, double t, S* out) const {
    if constexpr (std::is_same_v<S, double>) gammaFlat(g, q, fr, v, t, out);
    else gammaOf(g, q, fr, v, t, out);
  }

 private:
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
  MECHSYNTH_FLATTEN void forEachPhiqV_q(const GeometryT<double>& g, const double* q, const Frames<double>& fr,
                                        const double* v, F&& f) const {
    for (const auto& j : rev_) j.forEachPhiqV_q(g, fr, v, f);
    for (const auto& j : pri_) j.forEachPhiqV_q(g, q, fr, v, f);
    for (const auto& d : lin_) d.forEachPhiqV_q(g, q, fr, v, f);
  }
  /// f(row, col, value) for d(Phi_q^T lambda)/dq (only angle rows and columns).
  template <class F>
  MECHSYNTH_FLATTEN void forEachPhiqTL_q(const GeometryT<double>& g, const double* q, const Frames<double>& fr,
                                         const double* lambda, F&& f) const {
    for (const auto& j : rev_) j.forEachPhiqTL_q(g, fr, lambda, f);
    for (const auto& j : pri_) j.forEachPhiqTL_q(g, q, fr, lambda, f);
    for (const auto& d : lin_) d.forEachPhiqTL_q(g, q, fr, lambda, f);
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

  const std::vector<RevoluteConstraint>& revolutes() const { return rev_; }
  const std::vector<AngleDriverConstraint>& drivers() const { return drv_; }  ///< the angle drivers
  const std::vector<PrismaticConstraint>& prismatics() const { return pri_; }
  const std::vector<LinearDriverConstraint>& linearDrivers() const { return lin_; }

 private:
  int nq_ = 0, nc_ = 0;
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
