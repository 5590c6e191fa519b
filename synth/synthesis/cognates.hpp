// The Roberts-Chebyshev cognates of a four-bar: every four-bar coupler
// curve is traced by exactly three four-bars, whose fixed pivots O1, O2 and
// O3 = O1 + z (O2 - O1) form a triangle similar to the coupler's A B D
// (z = (D - A) / (B - A) as complex numbers). With r1 = A - O1 the crank,
// r3 = B - A the coupler and r4 = B - O2 the rocker:
//
//   right (pivots O3, O2): crank C3 - O3 = (1 - z) r1, coupler C3 B3 D with
//     D - C3 = z r4, rocker B3 - O2 = (z - 1) r3. Its crank turns with the
//     original's: driven by the same law it traces the timed trajectory, the
//     cognate that keeps the timing.
//   left (pivots O1, O3): crank A2 - O1 = z r3, coupler A2 C2 D with
//     D - A2 = r1, rocker C2 - O3 = z r4. Its coupler turns with the
//     original's crank and its crank with the original's coupler (a rocker
//     where the original is a crank-rocker), so it is driven by its coupler's
//     angle: it then traces the same timed trajectory, though no motor at a
//     fixed pivot can drive it so.
//
// Either cognate's links turn with the original's, so its dead centres are
// the original's (the coupler and rocker in line). The cognates keep the
// original's parameters: each point is an expression of them, so a cognate
// file is the cognate of every parameter set of the original.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <vector>

#include "mechsynth/multibody/model/model.hpp"

namespace mechsynth::synth {

struct Cognate {
  std::string name;   ///< "left" or "right"
  bool timed = false; ///< driven from a fixed pivot by the original's law (right)
  multibody::Model model;
  std::string text;   ///< the model as a linkage file, nominal values p, with a header saying what it is
};

/// The two cognates of a kinematic four-bar (fourBarShape) whose first output
/// point rides on its coupler, at nominal parameters p; left, then right.
/// Throws std::invalid_argument saying why a model has none (not a four-bar,
/// the output not on the coupler or on one of its joints, a degenerate
/// cognate at p).
std::vector<Cognate> fourBarCognates(const multibody::Model& m, std::span<const double> p);

}  // namespace mechsynth::synth

namespace mechsynth::synth {

/// The largest distance between the first output points of two runs, a at
/// parameters pa and b at pb, over the samples both reach (IDAS at rtol):
/// how closely a cognate traces its original [length]. `reached` gets the
/// samples compared, when given.
double traceDeviation(const multibody::Model& a, std::span<const double> pa, const multibody::Model& b,
                      std::span<const double> pb, double rtol, long* reached = nullptr);

}  // namespace mechsynth::synth

namespace mechsynth::synth {

/// The parameters at which the model itself is the timed (right) cognate of
/// its design p, when its family holds that cognate: its joints and output
/// point at t0 placed where the cognate's are (its drive law then gives the
/// same motion), found by Levenberg-Marquardt on those positions within the
/// box. Nothing where the model has no cognates or the closest design inside
/// the box misses them by more than 1e-9 of the model's size (the paper's
/// four-bar: its crank's pivot is fixed at the origin, the cognate's is O3).
std::optional<std::vector<double>> timedCognateInFamily(const multibody::Model& m, std::span<const double> p);

}  // namespace mechsynth::synth
