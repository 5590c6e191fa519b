// The applied forces of a model as generalised forces Q(q, v) in centroidal
// absolute coordinates (dynamic analysis: each body frame sits at its centre
// of mass, so M = diag(m, m, J) is constant): its elements (gravity,
// constant torques, spring-dampers; multibody/elements/) summed. The
// constant ones are summed once, at construction.
#pragma once

#include <vector>

#include "multibody/elements/constant_torque.hpp"
#include "multibody/elements/gravity.hpp"
#include "multibody/elements/spring_damper.hpp"

namespace mechsynth::multibody {

class Forces {
 public:
  explicit Forces(const Model& model);

  /// Diagonal of the mass matrix (nq).
  const Eigen::VectorXd& massDiagonal() const { return mass_; }

  /// Q(q, v) -> out (nq), templated so that initial conditions can be differentiated.
  template <class S>
  void generalized(const GeometryT<S>& g, const S* q, const S* v, S* out) const {
    for (int k = 0; k < nq_; ++k) out[k] = S(gravity_(k) + torque_(k));
    addSprings(g, q, v, out);
  }
  /// The springs' part of Q, added to out (valid for any body frames).
  template <class S>
  void addSprings(const GeometryT<S>& g, const S* q, const S* v, S* out) const {
    for (const auto& s : springs_) s.addQ(g, q, v, out);
  }
  /// f(row, col, dQ/dq) and f(row, nq + col, dQ/dv) for the springs' non-zeros.
  template <class F>
  void forEachJacobian(const GeometryT<double>& g, const double* q, const double* v, F&& f) const {
    for (const auto& s : springs_) s.forEachJacobian(g, q, v, nq_, f);
  }
  /// The constant torques' part of Q, added to out.
  void addTorques(double* out) const {
    for (const auto& t : torques_) t.addQ(out);
  }
  /// dQ/dp_k through the geometry, added to out (nq).
  void addQ_p(const Geometry& g, const double* q, const double* v, int k, double* out) const;

  double kineticEnergy(const double* v) const;
  /// Gravity's and the springs' potential energy at q.
  double potentialEnergy(const GeometryT<double>& g, const double* q) const;
  /// The work of the constant torques from q0 to q.
  double torqueWork(const double* q0, const double* q) const;

 private:
  int nq_ = 0;
  Eigen::VectorXd mass_;     // (nq) diag(M)
  Eigen::VectorXd gravity_;  // (nq) the weights' part of Q
  Eigen::VectorXd torque_;   // (nq) the torques' part of Q
  std::vector<GravityForce> weights_;
  std::vector<ConstantTorqueForce> torques_;
  std::vector<SpringDamperForce> springs_;
};

}  // namespace mechsynth::multibody
