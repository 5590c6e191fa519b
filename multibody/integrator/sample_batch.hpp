// The output points over the samples of one step: each formula as one loop
// over the samples, in free functions with restrict-qualified arrays so that
// the compiler vectorises them (the same loops inside the simulator's class
// stayed scalar: GCC could not rule out aliasing there).
#pragma once

namespace mechsynth::multibody::batch {

/// Newton's form out[j] = d_0 + (x_j - z_0) (d_1 + (x_j - z_1) (... d_K)),
/// d_i = d[i * stride] (step_history.hpp).
void newton(int m, const double* x, const double* d, int stride, const double* z, int K, double* out);

/// a = A(phi) s from the rotations (c, sn), and the point r + a.
void point(int m, const double* x, const double* y, const double* c, const double* sn, double sx, double sy,
           double* ax, double* ay, double* px, double* py);

/// d(r + A s)/dp = dr + perp(a) dphi + A ds, with dr_x, dr_y and dphi the
/// cubics cx, cy, cp (coefficients of u^0 .. u^3) at u.
void pointSensitivity(int m, const double* u, const double* cx, const double* cy, const double* cp, const double* c,
                      const double* sn, const double* ax, const double* ay, double dsx, double dsy, double* dx,
                      double* dy);

}  // namespace mechsynth::multibody::batch
