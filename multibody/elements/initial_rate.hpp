// An initial rate of a dynamic analysis as one velocity row R v = rate(p):
// a body's angular velocity (+1 at phi_b), a revolute joint's relative one
// (+1 at phi_j, -1 at phi_i) or a prismatic joint's slide rate (the linear
// driver's row, axis_row.hpp with e = u). The consistent initial velocities
// solve the constraints' velocity rows and these together (equations.cpp).
#pragma once

#include "mechsynth/multibody/elements/axis_row.hpp"

namespace mechsynth::multibody {

struct InitialRateRow {
  int bi = -1, bj = -1;  ///< moving bodies (-1: ground)
  int slide = -1;        ///< the prismatic joint of a slide rate (-1: an angular rate)
  AxisRow along;         ///< a slide rate's row
  int slot = 0;          ///< its value's place among the geometry's physical values

  InitialRateRow(const Model& m, const InitialRate& r, int rate_index) : slot(m.physicalLayout().rate(rate_index)) {
    if (r.kind == Driver::Kind::BodyAngle) {
      bj = movingBody(r.body);
    } else if (r.kind == Driver::Kind::JointAngle) {
      const auto& j = m.joints()[r.joint.u()];
      bi = movingBody(j.i), bj = movingBody(j.j);
    } else {
      slide = r.prismatic.value;
      along = AxisRow::of(m, m.prismatics()[r.prismatic.u()]);
    }
  }

  /// f(col, value) for the row R at q.
  template <class S, class F>
  void forEachColumn(const GeometryT<S>& g, const S* q, const Frames<S>& fr, F&& f) const {
    if (slide >= 0) {
      along.forEachGradient(along.parts(g, g.axis[static_cast<size_t>(slide)], q, fr), 0,
                            [&](int, int c, const S& v) { f(c, v); });
      return;
    }
    if (bj >= 0) f(3 * bj + 2, S(1.0));
    if (bi >= 0) f(3 * bi + 2, S(-1.0));
  }

  /// The prescribed rate [rad/s or length unit/s].
  template <class S>
  const S& value(const GeometryT<S>& g) const { return g.physical[static_cast<size_t>(slot)]; }
};

}  // namespace mechsynth::multibody
