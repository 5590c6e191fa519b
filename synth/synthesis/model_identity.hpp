// What a trained network is trained for: the linkage in canonical text, with
// every parameter at its lower bound and without grid steps (the network maps
// trajectories to parameters within their ranges, so nominal values and steps
// do not matter; geometry, masses, ranges, drive, outputs and samples do).
// Network files carry it, and every use of a network checks it.
#pragma once

#include <string>

#include "mechsynth/multibody/model/model.hpp"
#include "mechsynth/surrogate/model_file.hpp"

namespace mechsynth::synth {

std::string modelIdentity(const multibody::Model& m);

/// Empty when a network trained for `trained` may serve `model`; otherwise
/// why not: the first line where the two identities differ.
std::string identityMismatch(const std::string& trained, const std::string& model);

/// Throws std::invalid_argument unless `net` was trained for `model`.
void requireNetworkFor(const surrogate::SurrogateModel& net, const multibody::Model& model);

}  // namespace mechsynth::synth
