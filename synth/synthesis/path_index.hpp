// The nearest-neighbour inverse of a path: the training designs themselves,
// each filed under its whole cycle in the descriptor's frame
// (path_descriptor.hpp: centred, turned and scaled as the model allows, 64
// samples by arc length), its shape in units of that cycle's size. A query
// puts the points in their own frames (two where a rotation leaves two) and
// returns the K designs whose cycles pass nearest them (the mean squared
// distance from each point to the nearest sample, a one-way Chamfer
// distance: how fast the points run along the curve does not matter),
// scaled to the points' size, for the hybrid to place and refine as it does
// a network's estimates. The baseline a generative network has to beat
// (retrieval beat one in the field's own comparisons).
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "mechsynth/multibody/model/model.hpp"
#include "mechsynth/synth/synthesis/path_network.hpp"

namespace mechsynth::synth {

struct PathIndex {
  std::string model_identity;  ///< synth::modelIdentity of the model indexed
  PlacementFreedom freedom;    ///< the frame of the cycles
  int samples = 64;            ///< per descriptor
  std::vector<std::string> names;  ///< the shape's parameters
  std::vector<bool> sized;         ///< per name: in units of the cycle's size
  std::vector<float> descriptors;  ///< entries x (2 samples): each cycle in its first frame
  std::vector<double> shapes;      ///< entries x names
  std::vector<int32_t> design;     ///< per entry, the design it shows

  size_t entries() const { return design.size(); }
};

/// The index of the designs drawPathDesigns(model, o) draws: the same as a
/// path network's trained with the same seed and count.
PathIndex buildPathIndex(const multibody::Model& model, const PathTrainingOptions& o);

/// Written atomically; read back with a clear error for a missing, foreign,
/// truncated or corrupt file (std::runtime_error, common::InputError).
void savePathIndex(const std::string& path, const PathIndex& index);
PathIndex loadPathIndex(const std::string& path);

/// Throws std::invalid_argument unless the index was built for `model`.
void requireIndexFor(const PathIndex& index, const multibody::Model& model);

/// The K designs whose cycles pass nearest the points (x_i, y_i), nearest first, as pathEstimates returns a network's: every design
/// variable (`index`: model parameter indices), the placing ones at the
/// centre of [lower, upper], clipped into the bounds; the spread is the
/// indexed shapes' range. Throws std::invalid_argument if the index holds a
/// parameter the design does not vary.
PathEstimates nearestPathDesigns(const PathIndex& idx, const multibody::Model& model, const std::vector<int>& index,
                                 std::span<const double> lower, std::span<const double> upper,
                                 std::span<const double> x, std::span<const double> y, int K);

}  // namespace mechsynth::synth
