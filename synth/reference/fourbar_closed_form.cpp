#include "mechsynth/synth/reference/fourbar_closed_form.hpp"

#include <cmath>

namespace mechsynth::synth {

FourBarClosedForm::FourBarClosedForm(int samples, double sweep_rad, double duration_s)
    : omega_(sweep_rad / duration_s) {
  for (int k = 0; k < samples; ++k) {
    const double t = duration_s * k / (samples - 1);
    t_.push_back(t);
    c_.push_back(std::cos(omega_ * t));
    s_.push_back(std::sin(omega_ * t));
  }
}

namespace {
constexpr double kMuTol = 1e-6;

struct Links {
  double L2sq, L3sq, sigma;
};
Links links(const std::array<double, 6>& p) {
  const double ux = p[2] - p[0], uy = p[3] - p[1], wx = p[2] - p[4], wy = p[3] - p[5];
  // sigma: side of B relative to the line O2 -> A at t = 0
  const double cross = (p[0] - p[4]) * wy - (p[1] - p[5]) * wx;
  return {ux * ux + uy * uy, wx * wx + wy * wy, cross >= 0 ? 1.0 : -1.0};
}

// B at one sample; returns false if the loop cannot close or mu is within tolerance of 0 or pi.
bool solveB(double ax, double ay, double xO, double yO, const Links& L, double& bx, double& by) {
  const double dx = ax - xO, dy = ay - yO, Q = dx * dx + dy * dy;
  const double L2 = std::sqrt(L.L2sq), L3 = std::sqrt(L.L3sq);
  const double disc = ((L2 + L3) * (L2 + L3) - Q) * (Q - (L2 - L3) * (L2 - L3));
  const double k = (Q + L.L3sq - L.L2sq) / (2 * Q);
  const double h = L.sigma * std::sqrt(std::max(disc, 0.0)) / (2 * Q);
  bx = xO + k * dx - h * dy;
  by = yO + k * dy + h * dx;
  // transmission angle: tan(mu) = sqrt(disc) / (L2^2 + L3^2 - Q)
  const double C = L.L2sq + L.L3sq - Q;
  const double tmu = std::tan(kMuTol);
  return L.L3sq > 0.0 && Q > 0.0 && disc > 0.0 && disc >= tmu * tmu * C * C;
}
}  // namespace

bool FourBarClosedForm::trajectory(const std::array<double, 6>& p, Eigen::MatrixXd& E) const {
  const Links L = links(p);
  const auto n = static_cast<Eigen::Index>(t_.size());
  E.resize(n, 2);
  bool ok = true;
  for (Eigen::Index k = 0; k < n; ++k) {
    const double ax = p[0] * c_[k] - p[1] * s_[k], ay = p[0] * s_[k] + p[1] * c_[k];
    double bx, by;
    ok &= solveB(ax, ay, p[4], p[5], L, bx, by);
    E(k, 0) = 0.5 * (ax + bx);
    E(k, 1) = 0.5 * (ay + by);
  }
  return ok;
}

bool FourBarClosedForm::trajectoryJacobian(const std::array<double, 6>& p, Eigen::MatrixXd& E,
                                           Eigen::MatrixXd& J) const {
  const Links L = links(p);
  const auto n = static_cast<Eigen::Index>(t_.size());
  E.resize(n, 2);
  J.resize(2 * n, 6);
  bool ok = true;
  // half derivatives of L2^2 and L3^2 with respect to p
  const double ux = p[2] - p[0], uy = p[3] - p[1], wx = p[2] - p[4], wy = p[3] - p[5];
  const double hL2[6] = {-ux, -uy, ux, uy, 0, 0};
  const double hL3[6] = {0, 0, wx, wy, -wx, -wy};
  for (Eigen::Index k = 0; k < n; ++k) {
    const double c = c_[k], s = s_[k];
    const double ax = p[0] * c - p[1] * s, ay = p[0] * s + p[1] * c;
    double bx, by;
    ok &= solveB(ax, ay, p[4], p[5], L, bx, by);
    E(k, 0) = 0.5 * (ax + bx);
    E(k, 1) = 0.5 * (ay + by);
    // (B - A) . dB = (B - A) . dA + dL2^2/2 ; (B - O2) . dB = (B - O2) . dO2 + dL3^2/2
    const double r1x = bx - ax, r1y = by - ay, r2x = bx - p[4], r2y = by - p[5];
    const double det = r1x * r2y - r1y * r2x;
    const double dAx[6] = {c, -s, 0, 0, 0, 0}, dAy[6] = {s, c, 0, 0, 0, 0};
    const double dOx[6] = {0, 0, 0, 0, 1, 0}, dOy[6] = {0, 0, 0, 0, 0, 1};
    for (int j = 0; j < 6; ++j) {
      const double b1 = r1x * dAx[j] + r1y * dAy[j] + hL2[j];
      const double b2 = r2x * dOx[j] + r2y * dOy[j] + hL3[j];
      const double dBx = (r2y * b1 - r1y * b2) / det, dBy = (r1x * b2 - r2x * b1) / det;
      J(2 * k, j) = 0.5 * (dAx[j] + dBx);
      J(2 * k + 1, j) = 0.5 * (dAy[j] + dBy);
    }
  }
  return ok;
}

bool FourBarClosedForm::singular(const std::array<double, 6>& p) const {
  Eigen::MatrixXd E;
  return !trajectory(p, E);
}

std::optional<double> FourBarClosedForm::toggleAngle(const std::array<double, 6>& p) {
  const Links L = links(p);
  const double L1 = std::hypot(p[0], p[1]), G = std::hypot(p[4], p[5]);
  const double theta0 = std::atan2(p[1], p[0]), alpha = std::atan2(p[5], p[4]);
  const double L2 = std::sqrt(L.L2sq), L3 = std::sqrt(L.L3sq);
  std::optional<double> best;
  // |A(theta) - O2|^2 = L1^2 + G^2 - 2 L1 G cos(theta - alpha) = D^2 at a dead centre.
  for (double D : {L2 + L3, std::abs(L2 - L3)}) {
    const double cs = (L1 * L1 + G * G - D * D) / (2 * L1 * G);
    if (cs < -1.0 || cs > 1.0) continue;
    for (double sign : {1.0, -1.0}) {
      double th = alpha + sign * std::acos(cs);
      while (th <= theta0) th += 2 * M_PI;
      while (th > theta0 + 2 * M_PI) th -= 2 * M_PI;
      if (!best || th < *best) best = th;
    }
  }
  return best;
}

}  // namespace mechsynth::synth
