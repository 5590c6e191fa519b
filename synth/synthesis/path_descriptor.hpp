// What a network reads of a path without timing: the closed polygon through
// the points in order, resampled at equal arc length (so how fast the curve
// is traced does not matter), started and turned where its first harmonics
// say (so where the points start does not matter), and moved, turned and
// scaled as far as the model can realise (PlacementFreedom): the model's own
// placement then puts the predicted shape where the points are. The start and
// turn come from the Fourier coefficients c_1, c_-1 of the resampled curve:
// both real and positive. With a rotation that leaves two frames half a turn
// (and half the length) apart; both are returned, the network reads each.
#pragma once

#include <span>
#include <vector>

#include "mechsynth/synth/synthesis/path_alignment.hpp"

namespace mechsynth::synth {

struct PathDescriptor {
  std::vector<float> points;  ///< samples x 2, x then y per sample, in the canonical frame
  double size = 0;            ///< RMS distance of the resampled polygon's samples from their centroid [length]
  /// The frame: a point (x, y) is at ((x, y) - centre) turned by angle, over
  /// size where the model scales (as far as the freedom allows).
  double centre_x = 0, centre_y = 0, angle = 0;
  PlacementFreedom freedom;
  /// Points (x_i, y_i) in this frame, x then y per point.
  std::vector<float> inFrame(std::span<const double> x, std::span<const double> y) const;
};

/// The canonical frames of the points (x_i, y_i) in order: one, or two with
/// a rotation. Throws std::invalid_argument for fewer than 3 points or a
/// polygon without length or area to tell a frame by.
std::vector<PathDescriptor> describePath(std::span<const double> x, std::span<const double> y,
                                         const PlacementFreedom& freedom, int samples = 64);

}  // namespace mechsynth::synth
