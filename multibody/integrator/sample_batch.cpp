#include "mechsynth/multibody/integrator/sample_batch.hpp"

namespace mechsynth::multibody::batch {

void newton(int m, const double* __restrict x, const double* d, int stride, const double* z, int K,
            double* __restrict out) {
  const double top = d[K * stride];
  for (int j = 0; j < m; ++j) out[j] = top;
  for (int i = K - 1; i >= 0; --i) {
    const double di = d[i * stride], zi = z[i];
    for (int j = 0; j < m; ++j) out[j] = out[j] * (x[j] - zi) + di;
  }
}

void point(int m, const double* __restrict x, const double* __restrict y, const double* __restrict c,
           const double* __restrict sn, double sx, double sy, double* __restrict ax, double* __restrict ay,
           double* __restrict px, double* __restrict py) {
  for (int j = 0; j < m; ++j) {
    ax[j] = c[j] * sx - sn[j] * sy;
    ay[j] = sn[j] * sx + c[j] * sy;
    px[j] = x[j] + ax[j];
    py[j] = y[j] + ay[j];
  }
}

void pointSensitivity(int m, const double* __restrict u, const double* cx, const double* cy, const double* cp,
                      const double* __restrict c, const double* __restrict sn, const double* __restrict ax,
                      const double* __restrict ay, double dsx, double dsy, double* __restrict dx,
                      double* __restrict dy) {
  const double x0 = cx[0], x1 = cx[1], x2 = cx[2], x3 = cx[3];
  const double y0 = cy[0], y1 = cy[1], y2 = cy[2], y3 = cy[3];
  const double p0 = cp[0], p1 = cp[1], p2 = cp[2], p3 = cp[3];
  for (int j = 0; j < m; ++j) {
    const double uj = u[j];
    const double drx = ((x3 * uj + x2) * uj + x1) * uj + x0;
    const double dry = ((y3 * uj + y2) * uj + y1) * uj + y0;
    const double dphi = ((p3 * uj + p2) * uj + p1) * uj + p0;
    dx[j] = drx - ay[j] * dphi + c[j] * dsx - sn[j] * dsy;
    dy[j] = dry + ax[j] * dphi + sn[j] * dsx + c[j] * dsy;
  }
}

}  // namespace mechsynth::multibody::batch
