#include "multibody/dae/constraints.hpp"

#include <algorithm>

namespace mechsynth::multibody {

namespace {
int moving(BodyIndex b) { return b.value - 1; }  // ground -> -1
}  // namespace

Constraints::Constraints(const Model& model) : nq_(model.nq()), nc_(model.nc()) {
  for (const auto& j : model.joints())
    rev_.push_back({moving(j.i), moving(j.j), model.attachment(j.i, j.at), model.attachment(j.j, j.at)});
  for (const auto& d : model.drivers()) {
    if (d.kind == Driver::Kind::BodyAngle) {
      drv_.push_back({-1, moving(d.body), d.law, d.law.derivative(0, 0.0)});
    } else {
      const auto& j = model.joints()[d.joint.u()];
      drv_.push_back({moving(j.i), moving(j.j), d.law, d.law.derivative(0, 0.0)});
    }
  }
}

void Constraints::phiT(double t, double* out) const {
  int r = 2 * static_cast<int>(rev_.size());
  for (int k = 0; k < r; ++k) out[k] = 0.0;
  for (const auto& d : drv_) out[r++] = -d.law.derivative(1, t);
}

namespace {
// A(phi_b) times column k of the attachment's ds/dp.
Vec2<double> rotatedSp(const Geometry& g, const Frames<double>& fr, int b, int att, int k) {
  const Vec2<double> ds(g.s_p(2 * att, k), g.s_p(2 * att + 1, k));
  if (b < 0) return ds;
  const double c = fr[static_cast<size_t>(b)].x(), s = fr[static_cast<size_t>(b)].y();
  return {c * ds.x() - s * ds.y(), s * ds.x() + c * ds.y()};
}
Vec2<double> perp(const Vec2<double>& a) { return {-a.y(), a.x()}; }
}  // namespace

void Constraints::addPhi_p(const Geometry& g, const Frames<double>& fr, int k, double* out) const {
  int r = 0;
  for (const auto& j : rev_) {
    const Vec2<double> d = rotatedSp(g, fr, j.bi, j.ai, k) - rotatedSp(g, fr, j.bj, j.aj, k);
    out[r++] += d.x();
    out[r++] += d.y();
  }
  for (size_t d = 0; d < drv_.size(); ++d) out[r++] -= g.offset_p(static_cast<Eigen::Index>(d), k);
}

void Constraints::sensitivityResidual(const Geometry& g, const Frames<double>& fr, int ns, const double* dq,
                                      double* out) const {
  const auto m = static_cast<size_t>(ns);
  const Eigen::Index ld = g.s_p.rows();
  // sign (dr_b + perp(a) dphi_b + A_b ds/dp) of body b (ground: ds/dp) into a joint's rows
  auto add = [&](int b, int att, double sign, double* ox, double* oy) {
    const double* sx = g.s_p.data() + 2 * att;  // s_p(2 att, k) = sx[k ld]
    const double* sy = sx + 1;
    if (b < 0) {
      for (size_t k = 0; k < m; ++k) ox[k] += sign * sx[static_cast<Eigen::Index>(k) * ld], oy[k] += sign * sy[static_cast<Eigen::Index>(k) * ld];
      return;
    }
    const Vec2<double> a = rotate(fr, b, g.value.s[static_cast<size_t>(att)]);
    const double c = fr[static_cast<size_t>(b)].x() * sign, sn = fr[static_cast<size_t>(b)].y() * sign;
    const double ax = a.x() * sign, ay = a.y() * sign;
    const double* dx = dq + static_cast<size_t>(3 * b) * m;
    const double* dy = dx + m;
    const double* dphi = dy + m;
    for (size_t k = 0; k < m; ++k) {
      const double px = sx[static_cast<Eigen::Index>(k) * ld], py = sy[static_cast<Eigen::Index>(k) * ld];
      ox[k] += sign * dx[k] - ay * dphi[k] + c * px - sn * py;
      oy[k] += sign * dy[k] + ax * dphi[k] + sn * px + c * py;
    }
  };
  size_t r = 0;
  for (const auto& j : rev_) {
    double* ox = out + r * m;
    double* oy = ox + m;
    std::fill_n(ox, 2 * m, 0.0);
    add(j.bi, j.ai, 1.0, ox, oy);
    add(j.bj, j.aj, -1.0, ox, oy);
    r += 2;
  }
  for (size_t d = 0; d < drv_.size(); ++d, ++r) {
    const auto& dv = drv_[d];
    double* o = out + r * m;
    for (size_t k = 0; k < m; ++k) {
      double v = -g.offset_p(static_cast<Eigen::Index>(d), static_cast<Eigen::Index>(k));
      if (dv.bj >= 0) v += dq[static_cast<size_t>(3 * dv.bj + 2) * m + k];
      if (dv.bi >= 0) v -= dq[static_cast<size_t>(3 * dv.bi + 2) * m + k];
      o[k] = v;
    }
  }
}

void Constraints::addPhiqV_p(const Geometry& g, const Frames<double>& fr, const double* v, int k, double* out) const {
  int r = 0;
  for (const auto& j : rev_) {
    Vec2<double> d(0.0, 0.0);
    if (j.bi >= 0) d += v[3 * j.bi + 2] * perp(rotatedSp(g, fr, j.bi, j.ai, k));
    if (j.bj >= 0) d -= v[3 * j.bj + 2] * perp(rotatedSp(g, fr, j.bj, j.aj, k));
    out[r++] += d.x();
    out[r++] += d.y();
  }
}

void Constraints::addPhiqTL_p(const Geometry& g, const Frames<double>& fr, const double* lambda, int k, double* out) const {
  int r = 0;
  for (const auto& j : rev_) {
    const Vec2<double> l(lambda[r], lambda[r + 1]);
    if (j.bi >= 0) out[3 * j.bi + 2] += perp(rotatedSp(g, fr, j.bi, j.ai, k)).dot(l);
    if (j.bj >= 0) out[3 * j.bj + 2] -= perp(rotatedSp(g, fr, j.bj, j.aj, k)).dot(l);
    r += 2;
  }
}

double Constraints::driverAngle(const GeometryT<double>& g, int d, double t) const {
  const auto& law = drv_[static_cast<size_t>(d)].law;
  return g.driver_offset[static_cast<size_t>(d)] + law.derivative(0, t) - law.derivative(0, 0.0);
}

}  // namespace mechsynth::multibody
