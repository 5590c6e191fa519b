// The applied forces of a model as generalised forces Q(q, v) in centroidal
// absolute coordinates (dynamic analysis: each body frame sits at its centre
// of mass, so M = diag(m, m, J) is constant): its elements (gravity,
// constant torques, point forces, spring-dampers; multibody/elements/)
// summed. Their values (and the mass matrix, GeometryT::mass) come from the
// run's geometry, so that every one of them may depend on the parameters.
#pragma once

#include <vector>

#include "mechsynth/multibody/elements/constant_torque.hpp"
#include "mechsynth/multibody/elements/gravity.hpp"
#include "mechsynth/multibody/elements/point_force.hpp"
#include "mechsynth/multibody/elements/spring_damper.hpp"

namespace mechsynth::multibody {

class Forces {
 public:
  explicit Forces(const Model& model);

  /// Q(q, v) -> out (nq), templated so that initial conditions can be differentiated.
  template <class S>
  void generalized(const GeometryT<S>& g, const S* q, const S* v, S* out) const {
    for (int k = 0; k < nq_; ++k) out[k] = S(0.0);
    for (const auto& w : weights_) w.addQ(g, out);
    addElementForces(g, q, v, out);
  }
  /// Every part of Q but gravity's, added to out (valid for any body frames).
  template <class S>
  void addElementForces(const GeometryT<S>& g, const S* q, const S* v, S* out) const {
    for (const auto& t : torques_) t.addQ(g, out);
    for (const auto& f : point_forces_) f.addQ(g, q, out);
    for (const auto& s : springs_) s.addQ(g, q, v, out);
  }
  /// f(row, col, dQ/dq) and f(row, nq + col, dQ/dv) for the non-zeros.
  template <class F>
  void forEachJacobian(const GeometryT<double>& g, const double* q, const double* v, F&& f) const {
    for (const auto& s : springs_) s.forEachJacobian(g, q, v, nq_, f);
    for (const auto& p : point_forces_) p.forEachJacobian(g, q, f);
  }
  /// dQ/dp_k through the geometry and the physical values, added to out (nq).
  void addQ_p(const Geometry& g, const double* q, const double* v, int k, double* out) const;

  double kineticEnergy(const GeometryT<double>& g, const double* v) const;
  /// The potential energy at q: gravity's, the springs', the world-fixed point forces'.
  double potentialEnergy(const GeometryT<double>& g, const double* q) const;
  /// The work of the constant torques from q0 to q.
  double torqueWork(const GeometryT<double>& g, const double* q0, const double* q) const;
  /// The power of the forces without a potential: the dampers' (taken out)
  /// minus the body-fixed point forces' (put in), at (q, v).
  double nonConservativeLoss(const GeometryT<double>& g, const double* q, const double* v) const;

 private:
  int nq_ = 0;
  std::vector<GravityForce> weights_;
  std::vector<ConstantTorqueForce> torques_;
  std::vector<PointForceElement> point_forces_;
  std::vector<SpringDamperForce> springs_;
};

}  // namespace mechsynth::multibody
