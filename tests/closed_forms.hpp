// Closed forms the tests check against.
#pragma once

#include <cmath>

namespace mechsynth::testing {

/// Complete elliptic integral of the first kind K(k), by the arithmetic-geometric mean.
inline double ellipticK(double k) {
  double a = 1.0, b = std::sqrt(1.0 - k * k);
  for (int i = 0; i < 30; ++i) {
    const double an = 0.5 * (a + b);
    b = std::sqrt(a * b);
    a = an;
  }
  return M_PI / (2.0 * a);
}

}  // namespace mechsynth::testing
