// Free timing: a path's N points are passed at instants the synthesis finds
// along with the design. The instants are variables z = [tau_1, g_1 ..
// g_{N-1}]: the first instant and the gaps to the next, so that
// tau_i = tau_1 + g_1 + ... + g_{i-1} increase by construction. The model's
// span is one cycle of period T (a crank's turn); an instant past its end is
// taken modulo T (the motion repeats), and the order constraint (every
// point within one cycle: g_1 + ... + g_{N-1} <= T) is a residual that is
// zero where it holds. With the point's velocity as dE/dtau, the
// derivatives in z are exact.
#pragma once

#include <algorithm>
#include <cmath>
#include <span>
#include <vector>

namespace mechsynth::synth {

struct FreeTiming {
  int points = 0;       ///< N
  double t0 = 0.0;      ///< the cycle's start [s]
  double period = 1.0;  ///< T [s]

  int variables() const { return points; }
  /// tau_i, not wrapped (tau_1 in [t0, t0 + T], each gap in [0, T]).
  std::vector<double> instants(std::span<const double> z) const {
    std::vector<double> tau(static_cast<size_t>(points));
    double t = z[0];
    for (int i = 0; i < points; ++i) {
      if (i > 0) t += z[static_cast<size_t>(i)];
      tau[static_cast<size_t>(i)] = t;
    }
    return tau;
  }
  /// The instant within the cycle [t0, t0 + T) where the motion is simulated.
  double wrap(double tau) const {
    const double u = std::fmod(tau - t0, period);
    return t0 + (u < 0.0 ? u + period : u);
  }
  /// How far the points spread beyond one cycle [s] (0: the order holds).
  double orderExcess(std::span<const double> z) const {
    double sum = 0.0;
    for (int i = 1; i < points; ++i) sum += z[static_cast<size_t>(i)];
    return std::max(0.0, sum - period);
  }
  /// z of instants given in cyclic order (each taken modulo T).
  std::vector<double> fromInstants(const std::vector<double>& tau) const {
    std::vector<double> z(static_cast<size_t>(points));
    z[0] = wrap(tau[0]);
    for (int i = 1; i < points; ++i) {
      double g = std::fmod(tau[static_cast<size_t>(i)] - tau[static_cast<size_t>(i - 1)], period);
      z[static_cast<size_t>(i)] = g < 0.0 ? g + period : g;
    }
    return z;
  }
};

}  // namespace mechsynth::synth
