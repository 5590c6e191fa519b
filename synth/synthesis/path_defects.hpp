// What makes a synthesised mechanism a solution or not, beyond its error:
// the classical defects (../shared/spec/classical-synthesis.md). Order: a
// path's points visited in their order within one cycle. Circuit: the motion
// is simulated continuously from t0, so a completed run stays on one
// assembly branch by construction; a run that would need to change branch
// ends at the dead centre between them (Singular) instead. For a four-bar
// (three moving bodies, four revolutes, a driven crank pinned to ground):
// its Grashof class and its smallest transmission angle over the span.
#pragma once

#include <optional>
#include <span>
#include <string>

#include <Eigen/Core>

#include "multibody/integrator/simulator.hpp"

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

struct PathDefects {
  bool order_ok = true;        ///< the points in their order within one cycle
  double order_excess = 0;     ///< how far beyond one cycle they spread [s]
  bool circuit_ok = true;      ///< one assembly branch throughout (false: the run ended singular)
  std::optional<std::string> grashof;  ///< a four-bar's class
  bool grashof_crank = false;  ///< a Grashof crank-rocker
  std::optional<double> min_transmission_deg;  ///< a four-bar's smallest transmission angle over the span
  std::string text() const;    ///< one line for people
};

/// The defects of the mechanism at parameters p (simulated over the model's span).
PathDefects pathDefects(const multibody::Model& m, std::span<const double> p, double order_excess);

}  // namespace mechsynth::synth
