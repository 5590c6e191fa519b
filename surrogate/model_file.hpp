// A trained surrogate in one file: architecture, weights (float32), the
// input normalisation and the output parameters' names and ranges, behind a
// versioned header and a checksum. A truncated, corrupt or foreign file is a
// clear error, never a crash or a half-loaded network.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "mechsynth/surrogate/cvae.hpp"
#include "mechsynth/surrogate/mixture.hpp"
#include "mechsynth/surrogate/sequential.hpp"

namespace mechsynth::surrogate {

/// A network that reads a path without timing (synth/synthesis/path_descriptor.hpp):
/// the frame its input was put in, and which outputs are proportions of the
/// variables that scale the motion together (the lengths): each such output
/// is v / sum |v| over them; sum |v| is then scale_per_size times the path's
/// size (the training set's median; the placement fits the scale exactly).
struct PathReading {
  bool shift = false, rotate = false, scale = false;
  double scale_per_size = 1.0;
  std::vector<bool> sized;  ///< per output
};

struct SurrogateModel {
  PaperNetworkOptions arch;
  Sequential<float> net = paperNetwork<float>(arch);
  std::vector<double> input_offset, input_scale;  ///< per channel: x' = (x - offset) / scale
  std::vector<std::string> names;                 ///< output parameters
  std::vector<double> lower, upper;               ///< outputs are (p - lower) / (upper - lower)
  /// The model it was trained for, as synth::modelIdentity writes it; empty
  /// in files written before it was recorded.
  std::string model_identity;
  /// Set for a path network; a trajectory network reads timed samples.
  std::optional<PathReading> path;
  /// > 0: a mixture density network of that many components (mixture.hpp):
  /// arch.outputs = K (1 + 2 D) for the D named parameters.
  int mixture = 0;
  Mixture mixtureHead() const { return {mixture, static_cast<int>(names.size())}; }
  /// cvae.latent > 0: a conditional VAE (cvae.hpp) on the network's
  /// arch.outputs features, with its encoder and decoder.
  Cvae cvae;
  Sequential<float> encoder, decoder;
  /// Makes the encoder and decoder for cvae (zero weights).
  void makeCvae(const Cvae& c) {
    cvae = c;
    encoder = cvaeEncoder(arch.outputs, static_cast<int>(names.size()), c);
    decoder = cvaeDecoder(arch.outputs, static_cast<int>(names.size()), c);
  }
  /// Every trainable array: the network's, then the encoder's and the decoder's.
  std::vector<Seq<float>*> allWeights() {
    std::vector<Seq<float>*> w = net.weights();
    for (Sequential<float>* s : {&encoder, &decoder})
      for (Seq<float>* v : s->weights()) w.push_back(v);
    return w;
  }
  /// Zeroed gradients, one vector per layer: the network's, the encoder's, the decoder's.
  std::vector<std::vector<Seq<float>>> zeroGradients() const {
    auto g = net.zeroGradients();
    for (const Sequential<float>* s : {&encoder, &decoder})
      for (auto& layer : s->zeroGradients()) g.push_back(std::move(layer));
    return g;
  }
  long parameterCount() const { return net.parameterCount() + encoder.parameterCount() + decoder.parameterCount(); }
};

/// Written atomically (temporary file, then rename).
void saveModel(const std::string& path, const SurrogateModel& m);
/// Throws std::runtime_error naming the file and what is wrong with it
/// (common::InputError, an std::invalid_argument, for a missing or oversized one).
SurrogateModel loadModel(const std::string& path);
/// The file's bytes, and back (`name` for messages); checkpoints embed them.
std::string encodeModel(const SurrogateModel& m);
SurrogateModel decodeModel(const std::string& bytes, const std::string& name);

}  // namespace mechsynth::surrogate
