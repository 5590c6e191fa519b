// cos and sin of an angle near an anchor whose cos and sin are known: the
// rotation by the small difference d from short series (their truncation is
// below 1e-19 for |d| <= 0.2 rad), then one angle addition. An angle farther
// away takes std::cos and std::sin and becomes the anchor. Along a motion the
// angles of successive evaluations are close, and a sincos costs several
// times the series. The values depend on the anchor only by rounding; reset
// the anchor where results must not depend on what was evaluated before.
// For the output points only: in the equations that dependence (rounding,
// but not a function of the angle alone) made IDAS fail at rtol 1e-11 near a
// dead centre and in a dynamic run that passes close to one.
#pragma once

#include <cmath>

namespace mechsynth::multibody {

class RotationNear {
 public:
  static constexpr double kReach = 0.2;  ///< [rad]

  void reset() { anchored_ = false; }

  void at(double angle, double& c, double& s) {
    const double d = angle - angle_;
    if (!anchored_ || !(std::abs(d) <= kReach)) {
      angle_ = angle, cos_ = std::cos(angle), sin_ = std::sin(angle), anchored_ = true;
      c = cos_, s = sin_;
      return;
    }
    const double z = d * d;
    const double sd = d * (1 + z * (-1.0 / 6 + z * (1.0 / 120 + z * (-1.0 / 5040 + z * (1.0 / 362880 + z * (-1.0 / 39916800))))));
    const double cd = 1 + z * (-0.5 + z * (1.0 / 24 + z * (-1.0 / 720 + z * (1.0 / 40320 + z * (-1.0 / 3628800 + z / 479001600)))));
    c = cos_ * cd - sin_ * sd;
    s = sin_ * cd + cos_ * sd;
  }

  /// The same for n angles at once (the samples of one step): anchored at the
  /// first unless it is within reach of the anchor already; the series runs
  /// over all of them in one vectorised loop, and an angle beyond reach
  /// (rare: the angles of one step lie close together) takes a sincos.
  void at(const double* angle, int n, double* c, double* s) {
    if (n <= 0) return;
    if (!anchored_ || !(std::abs(angle[0] - angle_) <= kReach))
      angle_ = angle[0], cos_ = std::cos(angle[0]), sin_ = std::sin(angle[0]), anchored_ = true;
    series(angle, n, angle_, cos_, sin_, c, s);
    for (int j = 0; j < n; ++j)  // apart: a reduction in the loop above stops GCC vectorising it
      if (!(std::abs(angle[j] - angle_) <= kReach)) c[j] = std::cos(angle[j]), s[j] = std::sin(angle[j]);
  }

 private:
  static void series(const double* __restrict angle, int n, double a, double ca, double sa, double* __restrict c,
                     double* __restrict s) {
    for (int j = 0; j < n; ++j) {
      const double d = angle[j] - a, z = d * d;
      const double sd = d * (1 + z * (-1.0 / 6 + z * (1.0 / 120 + z * (-1.0 / 5040 + z * (1.0 / 362880 + z * (-1.0 / 39916800))))));
      const double cd = 1 + z * (-0.5 + z * (1.0 / 24 + z * (-1.0 / 720 + z * (1.0 / 40320 + z * (-1.0 / 3628800 + z / 479001600)))));
      c[j] = ca * cd - sa * sd;
      s[j] = sa * cd + ca * sd;
    }
  }

  double angle_ = 0.0, cos_ = 1.0, sin_ = 0.0;
  bool anchored_ = false;
};

}  // namespace mechsynth::multibody
