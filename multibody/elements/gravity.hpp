// Gravity g on a body of mass m, in centroidal coordinates (the body frame
// at its centre of mass): the generalised force Q_b += (m g, 0), constant;
// its potential energy -m g . r_b.
#pragma once

#include "multibody/elements/body_frames.hpp"

namespace mechsynth::multibody {

struct GravityForce {
  int body = -1;  ///< moving body
  Eigen::Vector2d weight = Eigen::Vector2d::Zero();  ///< m g [force unit]

  GravityForce(int moving_body, double mass, const Eigen::Vector2d& g) : body(moving_body), weight(mass * g) {}

  /// Q, added to out (nq).
  void addQ(double* out) const {
    out[3 * body] += weight.x();
    out[3 * body + 1] += weight.y();
  }
  /// Its potential energy -m g . r_b, added to V [force unit * length unit].
  void addPotentialEnergy(const double* q, double& V) const {
    V -= weight.x() * q[3 * body];
    V -= weight.y() * q[3 * body + 1];
  }
};

}  // namespace mechsynth::multibody
