// The timing-free surrogate: a network that reads a path's points (the
// canonical frame of path_descriptor.hpp) and predicts the shape of a
// mechanism that traces it, every design variable but those that place the
// whole motion (placement.hpp), the scaled ones in units of the path's size.
// Trained on random designs of the model that complete the cycle, each seen
// through random sets of points at random instants, as a user's target is;
// its estimate is then placed in closed form and refined (synthesis.hpp).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "mechsynth/multibody/model/model.hpp"
#include "mechsynth/surrogate/model_file.hpp"
#include "mechsynth/surrogate/training_data.hpp"
#include "mechsynth/synth/synthesis/path_descriptor.hpp"
#include "mechsynth/synth/synthesis/placement.hpp"

namespace mechsynth::synth {

struct PathTrainingOptions {
  int designs = 20000;                ///< random designs that complete the cycle
  int views = 2;                      ///< point sets drawn of each
  int points_min = 8, points_max = 32;  ///< points per set, drawn uniformly
  int samples = 64;                   ///< the descriptor's samples (the network's steps)
  int mixture = 0;                    ///< > 0: a mixture density network of that many components
  int cvae = 0;                       ///< > 0: a conditional VAE of that many latent dimensions (8 candidates per frame)
  uint64_t seed = 1;
  int threads = 2;
  bool progress = true;
  /// Whether the options make sense (positive counts, views 0 or more, 3 <= points_min <=
  /// points_max, one generative head at most); why not in *why.
  bool isValid(std::string* why) const;
};

struct PathTrainingSet {
  surrogate::MemoryTrainingData data{0, 1};
  /// names, ranges, path reading, architecture and identity set; the weights not trained
  surrogate::SurrogateModel network;
  Placement placement;
};

/// One random design of the model that completes the cycle, and what a
/// network or an index reads of it.
struct PathDesign {
  std::vector<double> params;        ///< every parameter
  std::vector<PathDescriptor> views;  ///< of random point sets (PathTrainingOptions::views)
  std::vector<PathDescriptor> whole;  ///< of the whole cycle's samples (when asked)
};

struct PathDesigns {
  Placement placement;
  std::vector<int> shape;   ///< the parameters that do not place the motion: what is predicted
  std::vector<bool> sized;  ///< per shape parameter: scaled with the motion
  std::vector<PathDesign> designs;
};

/// The designs of a training set (o.designs of them, o.seed, in parallel):
/// the same for the network and the nearest-neighbour index (path_index.hpp).
/// Throws std::invalid_argument as makePathTrainingSet.
PathDesigns drawPathDesigns(const multibody::Model& model, const PathTrainingOptions& o, bool whole);

/// Every design variable of the model (its parameters with their ranges).
/// Throws std::invalid_argument if no design in 1000 completes the cycle.
PathTrainingSet makePathTrainingSet(const multibody::Model& model, const PathTrainingOptions& o);

/// The network's designs for the points (x_i, y_i): one per frame (a
/// mixture's K per frame, most probable first), every
/// parameter in the design's order (`index`: model parameter indices), the
/// placement's variables at the centre of [lower, upper], the sized outputs
/// times the path's size, clipped into the bounds; and per variable the
/// width of the network's output range in its units (0 for those the
/// network does not predict): how far to look around an estimate.
struct PathEstimates {
  std::vector<std::vector<double>> designs;
  std::vector<double> spread;
};
/// Throws std::invalid_argument if the network is not a path network or
/// predicts a parameter the design does not vary.
PathEstimates pathEstimates(const surrogate::SurrogateModel& net, const multibody::Model& model,
                            const std::vector<int>& index, std::span<const double> lower, std::span<const double> upper,
                            std::span<const double> x, std::span<const double> y);

}  // namespace mechsynth::synth
