// A constant force F at point P of body b, in centroidal absolute
// coordinates: with a = A s_P (P's offset from the centre of mass) and F_w
// the force in world axes (F itself, or A F for a force fixed in the body),
//   Q_b += (F_w, perp(a) . F_w).
// Fixed in the world: dQ_phi/dphi = -a . F. Fixed in the body: dQ_xy/dphi =
// perp(F_w) and Q_phi = s x F does not depend on phi. The parameters enter
// through s_P and F. Fixed in the world it has the potential -F . r_P.
#pragma once

#include "mechsynth/multibody/elements/body_frames.hpp"

namespace mechsynth::multibody {

struct PointForceElement {
  int body = -1;        ///< moving body
  int att = 0;          ///< the attachment of P
  int slot = 0;         ///< F's place among the geometry's physical values (x, y)
  bool in_body = false;

  PointForceElement(const Model& m, const PointForce& f, int force_index)
      : body(movingBody(f.body)), att(m.attachment(f.body, f.at)), slot(m.physicalLayout().force(force_index)),
        in_body(f.in_body_frame) {}

  template <class S>
  Vec2<S> force(const GeometryT<S>& g) const {
    return Vec2<S>(g.physical[static_cast<size_t>(slot)], g.physical[static_cast<size_t>(slot + 1)]);
  }
  template <class S>
  static Vec2<S> turn(const S& phi, const Vec2<S>& x) {
    using std::cos, std::sin;
    const S c = cos(phi), s = sin(phi);
    return Vec2<S>(c * x.x() - s * x.y(), s * x.x() + c * x.y());
  }

  /// Q(q), added to out (nq).
  template <class S>
  void addQ(const GeometryT<S>& g, const S* q, S* out) const {
    const S& phi = q[3 * body + 2];
    const Vec2<S> a = turn(phi, g.s[static_cast<size_t>(att)]);
    const Vec2<S> F = in_body ? turn(phi, force(g)) : force(g);
    out[3 * body] += F.x();
    out[3 * body + 1] += F.y();
    out[3 * body + 2] += a.x() * F.y() - a.y() * F.x();
  }

  /// f(row, col, dQ/dq) for its non-zeros.
  template <class F>
  void forEachJacobian(const GeometryT<double>& g, const double* q, F&& f) const {
    const double phi = q[3 * body + 2];
    const int c = 3 * body + 2;
    if (in_body) {
      const Vec2<double> Fw = turn(phi, force(g));
      f(3 * body, c, -Fw.y());
      f(3 * body + 1, c, Fw.x());
    } else {
      f(c, c, -turn(phi, g.s[static_cast<size_t>(att)]).dot(force(g)));
    }
  }

  /// dQ/dp_k through s_P and F, added to out (nq).
  void addQ_p(const Geometry& g, const double* q, int k, double* out) const {
    const double phi = q[3 * body + 2];
    const Vec2<double> a = turn(phi, g.value.s[static_cast<size_t>(att)]);
    const Vec2<double> da = turn(phi, Vec2<double>(g.s_p(2 * att, k), g.s_p(2 * att + 1, k)));
    const Vec2<double> dF_own(g.physical_p(slot, k), g.physical_p(slot + 1, k));
    const Vec2<double> F = in_body ? turn(phi, force(g.value)) : force(g.value);
    const Vec2<double> dF = in_body ? turn(phi, dF_own) : dF_own;
    out[3 * body] += dF.x();
    out[3 * body + 1] += dF.y();
    out[3 * body + 2] += da.x() * F.y() - da.y() * F.x() + a.x() * dF.y() - a.y() * dF.x();
  }

  /// Its potential energy -F . r_P (fixed in the world; 0 otherwise, see work()).
  double potentialEnergy(const GeometryT<double>& g, const double* q) const {
    if (in_body) return 0.0;
    const Vec2<double> r = Vec2<double>(q[3 * body], q[3 * body + 1]) + turn(q[3 * body + 2], g.s[static_cast<size_t>(att)]);
    return -force(g).dot(r);
  }
  /// Its power F_w . v_P at (q, v): a force fixed in the body does work along the path.
  double power(const GeometryT<double>& g, const double* q, const double* v) const {
    const double phi = q[3 * body + 2];
    const Vec2<double> a = turn(phi, g.s[static_cast<size_t>(att)]);
    const Vec2<double> vP = Vec2<double>(v[3 * body], v[3 * body + 1]) + v[3 * body + 2] * perp(a);
    return (in_body ? turn(phi, force(g)) : force(g)).dot(vP);
  }
};

}  // namespace mechsynth::multibody
