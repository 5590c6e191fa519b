// What makes a synthesised mechanism a solution or not, beyond its error:
// the classical defects of path synthesis (examples/classical/README.md). Order: a
// path's points visited in their order within one cycle. Circuit: the motion
// is simulated continuously from t0, so a completed run stays on one
// assembly branch by construction; a run that would need to change branch
// ends at the dead centre between them (Singular) instead. For a four-bar
// (three moving bodies, four revolutes, a driven crank pinned to ground):
// its Grashof class and its smallest transmission angle over the span.
#pragma once

#include <array>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mechsynth/multibody/integrator/simulator.hpp"

namespace mechsynth::synth {

/// The link lengths of a four-bar at the parameters' assembly (t0) and the
/// places of the rocker's and coupler's joints, when the model is one.
struct FourBarLinks {
  double ground = 0, crank = 0, coupler = 0, rocker = 0;
  /// s + l <= p + q (the shortest link turns fully relative to the others).
  bool grashof() const;
  /// "crank-rocker", "double-crank", "double-rocker", "rocker-crank" (Grashof,
  /// by which link is shortest) or "non-Grashof triple-rocker".
  std::string grashofClass() const;
  /// The Grashof crank-rocker conditions as two quantities that are <= 0
  /// where they hold: s + l - p - q, and crank - min(ground, coupler, rocker).
  Eigen::Vector2d crankRockerExcess() const;
  /// The same with its derivative (2 x ns) from the links' (4 x ns: ground, crank, coupler, rocker).
  Eigen::Vector2d crankRockerExcess(const Eigen::MatrixXd& dlinks, Eigen::MatrixXd& dexcess) const;
};

/// The four-bar this model is (joint indices into model.joints()), if it is one.
struct FourBarShape {
  int crank_body = 0, rocker_body = 0, coupler_body = 0;  ///< model body indices
  int O1 = 0, O2 = 0, A = 0, B = 0;                        ///< joints: crank-ground, rocker-ground, crank-coupler, coupler-rocker
};
std::optional<FourBarShape> fourBarShape(const multibody::Model& m);

/// Its links at parameters p, and d(links)/dp for the `sens` parameters (4 x ns, rows ground, crank, coupler, rocker).
FourBarLinks fourBarLinks(const multibody::Model& m, const FourBarShape& s, std::span<const double> p,
                          const std::vector<int>& sens = {}, Eigen::MatrixXd* d = nullptr);

/// Whether the driver turns the crank backwards: a revolute's relative
/// angle with the crank as its first body (ground relative to the crank).
bool crankDriveReversed(const multibody::Model& m, const FourBarShape& s);

/// The crank's travel over the model's span from its driver's law: the
/// least and greatest turn from its angle at t0 [rad] (sampled finely; the
/// law does not depend on the parameters).
std::array<double, 2> crankTravel(const multibody::Model& m, const FourBarShape& s);

/// The extremes over the crank's travel of the cosine of the transmission
/// angle (coupler A -> B against rocker O2 -> B), in closed form:
/// cos mu = (b^2 + c^2 - a^2 - d^2 + 2 a d cos theta) / (2 b c) with a the
/// crank, b the coupler, c the rocker, d the ground and theta the crank's
/// angle from O1 -> O2, affine in cos theta, so its extremes lie where
/// cos theta has its extremes over the travel. {least, greatest}, with
/// their derivatives (2 x ns) in the `sens` parameters when d; beyond
/// [-1, 1] the four-bar cannot assemble there.
Eigen::Vector2d transmissionCosines(const multibody::Model& m, const FourBarShape& s, std::span<const double> p,
                                    const std::array<double, 2>& travel, const std::vector<int>& sens = {},
                                    Eigen::MatrixXd* d = nullptr);

struct PathDefects {
  bool order_ok = true;        ///< the points in their order within one cycle
  double order_excess = 0;     ///< how far beyond one cycle they spread [s]
  bool circuit_ok = true;      ///< one assembly branch throughout (false: the run ended singular)
  bool closed_loop = true;     ///< the joints close a loop (an open chain has no circuits to keep)
  std::optional<std::string> grashof;  ///< a four-bar's class
  bool grashof_crank = false;  ///< a Grashof crank-rocker
  std::optional<double> min_transmission_deg;  ///< a four-bar's smallest transmission angle over the span
  std::optional<double> grashof_margin;  ///< (p + q - s - l) / l: below 0 non-Grashof, near 0 the change-point borderline
  std::string text() const;    ///< one line for people
  /// What a designer should know before building it: a transmission angle
  /// within 10 deg of a dead centre, a Grashof margin within 2 % of the
  /// borderline (the linkage nears a change point, where it can switch
  /// branch), a defect of order or circuit.
  std::vector<std::string> warnings() const;
};

/// The defects of the mechanism at parameters p (simulated over the model's span).
PathDefects pathDefects(const multibody::Model& m, std::span<const double> p, double order_excess);

}  // namespace mechsynth::synth
