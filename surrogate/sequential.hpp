// A chain of layers; forward keeps every layer's input and cache, backward
// runs the chain in reverse. The paper's network is a named preset.
#pragma once

#include <stdexcept>
#include <utility>

#include "mechsynth/surrogate/activation.hpp"
#include "mechsynth/surrogate/dense.hpp"
#include "mechsynth/surrogate/gru.hpp"
#include "mechsynth/surrogate/max_pool1d.hpp"
#include "mechsynth/surrogate/separable_conv1d.hpp"

namespace mechsynth::surrogate {

template <class S>
struct Trace {
  std::vector<Seq<S>> inputs;  ///< the input of each layer
  std::vector<Cache<S>> caches;
  Seq<S> output;
  mutable Seq<S> d, dn;  ///< backward's running gradient (reused)
};

template <class S>
class Sequential {
 public:
  Sequential& add(std::unique_ptr<Layer<S>> l) {
    layers_.push_back(std::move(l));
    return *this;
  }
  /// `in` is a batch of n samples (layout in layer.hpp); tr.output has n rows.
  void forward(const Seq<S>& in, Trace<S>& tr, Eigen::Index n = 1) const {
    const size_t L = layers_.size();
    if (L == 0) throw std::logic_error("empty network");
    tr.inputs.resize(L);
    tr.caches.resize(L);
    tr.inputs[0] = in;
    for (size_t k = 0; k < L; ++k) layers_[k]->forward(tr.inputs[k], k + 1 < L ? tr.inputs[k + 1] : tr.output, tr.caches[k], n);
  }
  /// grads (one vector per layer, each like that layer's weights()) += d loss / d weights.
  void backward(const Trace<S>& tr, const Seq<S>& dout, std::vector<std::vector<Seq<S>>>& grads,
                Eigen::Index n = 1) const {
    tr.d = dout;
    for (size_t k = layers_.size(); k-- > 0;) {
      layers_[k]->backward(tr.inputs[k], tr.d, tr.caches[k], tr.dn, grads[k], n);
      tr.d.swap(tr.dn);
    }
  }
  /// Zeroed gradients shaped like the weights.
  std::vector<std::vector<Seq<S>>> zeroGradients() const {
    std::vector<std::vector<Seq<S>>> g(layers_.size());
    for (size_t k = 0; k < layers_.size(); ++k)
      for (const auto* w : std::as_const(*layers_[k]).weights()) g[k].push_back(Seq<S>::Zero(w->rows(), w->cols()));
    return g;
  }
  std::vector<Seq<S>*> weights() {
    std::vector<Seq<S>*> w;
    for (auto& l : layers_)
      for (auto* p : l->weights()) w.push_back(p);
    return w;
  }
  long parameterCount() const {
    long n = 0;
    for (const auto& l : layers_) n += l->parameterCount();
    return n;
  }
  size_t size() const { return layers_.size(); }
  const Layer<S>& layer(size_t k) const { return *layers_[k]; }

 private:
  std::vector<std::unique_ptr<Layer<S>>> layers_;
};

struct PaperNetworkOptions {
  int steps = 500, channels = 2, filters = 32, kernel = 5, pool = 2, gru1 = 64, gru2 = 16, outputs = 6;
};

/// SeparableConv1D -> ReLU -> MaxPool1D -> GRU(sequences) -> GRU(last) -> Dense (the paper's section 3.3).
template <class S>
Sequential<S> paperNetwork(const PaperNetworkOptions& o = {}) {
  Sequential<S> net;
  net.add(std::make_unique<SeparableConv1D<S>>(o.channels, o.filters, o.kernel))
      .add(std::make_unique<Activation<S>>(ActivationKind::Relu))
      .add(std::make_unique<MaxPool1D<S>>(o.pool))
      .add(std::make_unique<GRU<S>>(o.filters, o.gru1, true))
      .add(std::make_unique<GRU<S>>(o.gru1, o.gru2, false))
      .add(std::make_unique<Dense<S>>(o.gru2, o.outputs));
  return net;
}

// Compiled once, in instantiations.cpp, for the two scalars in use.
extern template class Sequential<float>;
extern template class Sequential<double>;

}  // namespace mechsynth::surrogate
