// Matching a path's target points with a design's curve (its output point
// at the model's samples over one cycle): which sample each point is nearest
// in order along the cycle, and, where the model lets its whole motion be
// moved, the similarity (shift, rotation, scale) that brings the curve
// through the points. The global search of a path screens many designs by
// this: a design whose curve has the right shape anywhere is a good start
// once placed (placement.hpp), whatever its random pivot and angle.
#pragma once

#include <span>
#include <vector>

#include <Eigen/Core>

namespace mechsynth::synth {

/// x -> scale R(angle) x + shift.
struct Similarity {
  double scale = 1.0, angle = 0.0;
  Eigen::Vector2d shift = Eigen::Vector2d::Zero();
  Eigen::Vector2d operator()(const Eigen::Vector2d& x) const;
};

/// Which parts of a similarity the model can realise.
struct PlacementFreedom {
  bool shift = false, rotate = false, scale = false;
  double min_scale = 0.0, max_scale = 1e300;  ///< the scales the design's bounds allow
  bool any() const { return shift; }  ///< rotation and scale are fitted only with the shift
};

/// The samples (rows of curve, S x 2, one cycle) assigned to the points in
/// order along the cycle, each point's at or after the one before and all
/// within one turn from the first, of least total squared distance.
struct PathMatch {
  std::vector<Eigen::Index> sample;  ///< per point, a row of the curve
  std::vector<bool> wrapped;         ///< per point: its sample lies one cycle after the first point's
  double cost = 0.0;                 ///< sum of squared distances [length^2]
};
PathMatch orderedMatch(const Eigen::MatrixXd& curve, std::span<const double> x, std::span<const double> y);

/// The similarity within `freedom` of least sum |T(src_i) - dst_i|^2 (rows
/// x, y); the identity where the freedom has no shift.
Similarity fitSimilarity(const Eigen::MatrixXd& src, const Eigen::MatrixXd& dst, PlacementFreedom freedom);

struct PathAlignment {
  Similarity placement;  ///< to apply to the design's motion
  PathMatch match;       ///< of the placed curve
};
/// The placement and ordered match of least cost: from start guesses that
/// spread the points along the curve by their share of the target's length
/// (several starting samples and extents), alternately matching and fitting
/// (an ordered iterative closest point) until the cost stops falling.
PathAlignment alignPath(const Eigen::MatrixXd& curve, std::span<const double> x, std::span<const double> y,
                        PlacementFreedom freedom);

/// How far apart two closed curves' shapes are (rows x, y: samples of each),
/// the Chamfer distance of the field's benchmarks (LInK): each curve
/// centred on its samples' mean and scaled to unit RMS radius, the second
/// turned by the angle that brings it nearest, then the mean distance from
/// each sample to the other curve's nearest sample, both ways, added. 0 for
/// one shape moved, turned or scaled; no reflection.
double chamferDistance(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b);

}  // namespace mechsynth::synth
