// A constant torque tau on a body: the generalised force Q_phi += tau,
// independent of q and v (no Jacobian blocks); its work from the start is
// tau (phi - phi0), which the energy balance subtracts. The parameters enter
// through tau.
#pragma once

#include "mechsynth/multibody/elements/body_frames.hpp"

namespace mechsynth::multibody {

struct ConstantTorqueForce {
  int body = -1;  ///< moving body (-1: ground, where it does nothing)
  int slot = 0;   ///< tau's place among the geometry's physical values

  ConstantTorqueForce(const Model& m, const Torque& t, int torque_index)
      : body(movingBody(t.body)), slot(m.physicalLayout().torque(torque_index)) {}

  template <class S>
  const S& value(const GeometryT<S>& g) const { return g.physical[static_cast<size_t>(slot)]; }

  /// Q, added to out (nq).
  template <class S>
  void addQ(const GeometryT<S>& g, S* out) const {
    if (body >= 0) out[3 * body + 2] += value(g);
  }
  /// dQ/dp_k, added to out (nq).
  void addQ_p(const Geometry& g, int k, double* out) const {
    if (body >= 0) out[3 * body + 2] += g.physical_p(slot, k);
  }
  /// Its work between q0 and q.
  double work(const GeometryT<double>& g, const double* q0, const double* q) const {
    return body >= 0 ? value(g) * (q[3 * body + 2] - q0[3 * body + 2]) : 0.0;
  }
};

}  // namespace mechsynth::multibody
