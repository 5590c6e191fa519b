// Closed-form kinematics of the reference four-bar, independent of the
// multibody engine (used to check it and as the speed baseline).
//
// A(t) = R(w t) A0 with w = pi/6 rad/s. B is the intersection of the circles
// |B - A| = L2 and |B - O2| = L3 on the side fixed at t = 0:
//   d = A - O2, Q = |d|^2, B = O2 + k d + sigma h perp(d),
//   k = (Q + L3^2 - L2^2) / (2Q), h = sqrt(((L2+L3)^2 - Q)(Q - (L2-L3)^2)) / (2Q).
// dB/dp by implicit differentiation of the two circle equations.
// Singular: at some sample no intersection, or the transmission angle (between
// B - A and B - O2) within 1e-6 rad of 0 or pi.
#pragma once

#include <array>
#include <optional>
#include <vector>

#include <Eigen/Core>

namespace mechsynth::synth {

class FourBarClosedForm {
 public:
  explicit FourBarClosedForm(int samples = 500, double sweep_rad = M_PI / 6.0, double duration_s = 1.0);

  /// E at the samples (samples x 2); false if singular.
  bool trajectory(const std::array<double, 6>& p, Eigen::MatrixXd& E) const;
  /// E and dE/dp (2*samples x 6, rows x0 y0 x1 y1 ...); false if singular.
  bool trajectoryJacobian(const std::array<double, 6>& p, Eigen::MatrixXd& E, Eigen::MatrixXd& J) const;
  bool singular(const std::array<double, 6>& p) const;
  /// The first crank angle after the initial one at which the coupler and the
  /// rocker are collinear (a dead centre) [rad, absolute]; none if never.
  static std::optional<double> toggleAngle(const std::array<double, 6>& p);
  const std::vector<double>& times() const { return t_; }

 private:
  std::vector<double> t_, c_, s_;
  double omega_;
};

}  // namespace mechsynth::synth
