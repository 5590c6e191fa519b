// Gravity g on a body of mass m, in centroidal coordinates (the body frame
// at its centre of mass): the generalised force Q_b += (m g, 0), constant in
// q and v; its potential energy -m g . r_b. The parameters enter through m
// and g.
#pragma once

#include "mechsynth/multibody/elements/body_frames.hpp"

namespace mechsynth::multibody {

struct GravityForce {
  int body = -1;  ///< moving body
  int slot = 0;   ///< g's place among the geometry's physical values (x, y)

  GravityForce(const Model& m, int moving_body) : body(moving_body), slot(m.physicalLayout().gravity) {}

  template <class S>
  Vec2<S> weight(const GeometryT<S>& g) const {
    const S& m = g.mass(3 * body);
    return Vec2<S>(m * g.physical[static_cast<size_t>(slot)], m * g.physical[static_cast<size_t>(slot + 1)]);
  }
  /// Q, added to out (nq).
  template <class S>
  void addQ(const GeometryT<S>& g, S* out) const {
    const Vec2<S> w = weight(g);
    out[3 * body] += w.x();
    out[3 * body + 1] += w.y();
  }
  /// dQ/dp_k = dm/dp_k g + m dg/dp_k, added to out (nq).
  void addQ_p(const Geometry& geo, int k, double* out) const {
    const auto& g = geo.value;
    const double m = g.mass(3 * body), dm = geo.mass_p(3 * body, k);
    for (int r = 0; r < 2; ++r)
      out[3 * body + r] += dm * g.physical[static_cast<size_t>(slot + r)] + m * geo.physical_p(slot + r, k);
  }
  /// Its potential energy -m g . r_b, added to V [force unit * length unit].
  void addPotentialEnergy(const GeometryT<double>& g, const double* q, double& V) const {
    const Vec2<double> w = weight(g);
    V -= w.x() * q[3 * body] + w.y() * q[3 * body + 1];
  }
};

}  // namespace mechsynth::multibody
