// A constant torque tau on a body: the generalised force Q_phi += tau,
// independent of q and v (no Jacobian blocks); its work from the start is
// tau (phi - phi0), which the energy balance subtracts.
#pragma once

#include "multibody/elements/body_frames.hpp"

namespace mechsynth::multibody {

struct ConstantTorqueForce {
  int body = -1;  ///< moving body (-1: ground, where it does nothing)
  double value = 0.0;  ///< [force unit * length unit]

  explicit ConstantTorqueForce(const Torque& t) : body(movingBody(t.body)), value(t.value) {}

  /// Q, added to out (nq).
  void addQ(double* out) const {
    if (body >= 0) out[3 * body + 2] += value;
  }
  /// Its work between q0 and q.
  double work(const double* q0, const double* q) const {
    return body >= 0 ? value * (q[3 * body + 2] - q0[3 * body + 2]) : 0.0;
  }
};

}  // namespace mechsynth::multibody
