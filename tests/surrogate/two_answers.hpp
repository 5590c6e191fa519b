// A problem with two answers to one input, for the generative heads' tests:
// every sample reads the same input, its one parameter is 0.2 or 0.8, half
// each. A regression can only return their mean.
#pragma once

#include <cmath>
#include <vector>

#include "mechsynth/surrogate/model_file.hpp"
#include "mechsynth/surrogate/trainer.hpp"
#include "mechsynth/surrogate/training_data.hpp"

namespace mechsynth::testing {

struct TwoAnswers {
  surrogate::PaperNetworkOptions arch;
  surrogate::MemoryTrainingData data{32, 1};  ///< 2 x arch.steps floats per sample
  std::vector<float> input;
  TwoAnswers() {
    arch.steps = 16, arch.gru1 = 8, arch.gru2 = 8, arch.filters = 4;
    input.resize(static_cast<size_t>(2 * arch.steps));
    for (size_t k = 0; k < input.size(); ++k) input[k] = static_cast<float>(std::sin(0.3 * static_cast<double>(k)));
    for (int i = 0; i < 400; ++i) {
      const double p = i % 2 ? 0.8 : 0.2;
      data.add(input.data(), &p);
    }
  }
  /// A network for parameter p in [0, 1] with `outputs` outputs (its head set by `head`), trained 60 epochs.
  template <class Head>
  surrogate::SurrogateModel trained(int outputs, const Head& head, uint64_t seed) const {
    surrogate::SurrogateModel m;
    m.names = {"p"}, m.lower = {0.0}, m.upper = {1.0};
    m.arch = arch;
    m.arch.outputs = outputs;
    m.net = surrogate::paperNetwork<float>(m.arch);
    head(m);
    surrogate::TrainOptions o;
    o.lambda = 0, o.rmse_samples = 0, o.epochs = 60, o.batch = 40, o.seed = seed, o.validation_fraction = 0.1;
    o.adam.learning_rate = 1e-2;
    surrogate::Trainer t(m, data, nullptr, o);
    t.initialise();
    for (int e = 0; e < o.epochs; ++e) t.trainEpoch();
    return m;
  }
};

}  // namespace mechsynth::testing
