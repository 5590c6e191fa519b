// What every constraint element provides, one signature for all, so that
// the composers of dae/constraints.hpp are one fold over the element kinds:
//   phi, forEachPhiq, gamma                    (rows, Jacobian, acceleration)
//   phiT, forEachPhiqV_q, forEachPhiqTL_q      (time and second derivatives)
//   addPhi_p, sensitivityResidual, addPhiqV_p, addPhiqTL_p  (parameters)
// An element whose term vanishes inherits its no-op from ConstraintElement.
// A joint kind (model.hpp's JointKinds) names its element by ElementOf; the
// element checks the joint (fault) before the builder accepts it.
#pragma once

#include <algorithm>
#include <string>

#include "mechsynth/multibody/elements/body_frames.hpp"

namespace mechsynth::multibody {

/// The element of joint kind K: ElementOf<K>::type, specialised beside it.
template <class K>
struct ElementOf;

struct ConstraintElement {
  void phiT(double, double*) const {}
  template <class F>
  void forEachPhiqV_q(const GeometryT<double>&, const double*, const Frames<double>&, const double*, F&&) const {}
  template <class F>
  void forEachPhiqTL_q(const GeometryT<double>&, const double*, const Frames<double>&, const double*, F&&) const {}
  void addPhiqV_p(const Geometry&, const double*, const Frames<double>&, const double*, int, double*) const {}
  void addPhiqTL_p(const Geometry&, const double*, const Frames<double>&, const double*, int, double*) const {}
};

/// Why body b cannot take part in an element (empty if it can): unknown, or
/// ground where `moving` asks for a moving body.
inline std::string bodyFault(const Model& m, BodyIndex b, bool moving = false) {
  if (!b.valid() || b.u() >= m.bodies().size()) return "unknown body";
  if (moving && b.value == 0) return "needs a moving body";
  return "";
}

/// Whether body b lists point p (ground carries every point its joints use).
inline bool carries(const Model& m, BodyIndex b, PointIndex p) {
  if (b.value == 0) return true;
  const auto& pts = m.bodies()[b.u()].points;
  return std::find(pts.begin(), pts.end(), p) != pts.end();
}

}  // namespace mechsynth::multibody
