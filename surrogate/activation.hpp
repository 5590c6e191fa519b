// Element-wise activations: ReLU, tanh, identity.
#pragma once

#include "mechsynth/surrogate/layer.hpp"

namespace mechsynth::surrogate {

enum class ActivationKind { Linear, Relu, Tanh };

template <class S>
class Activation final : public Layer<S> {
 public:
  explicit Activation(ActivationKind k) : k_(k) {}
  std::string name() const override {
    return k_ == ActivationKind::Relu ? "ReLU" : k_ == ActivationKind::Tanh ? "tanh" : "linear";
  }
  std::pair<int, int> outputShape(int steps, int channels) const override { return {steps, channels}; }
  void forward(const Seq<S>& in, Seq<S>& out, Cache<S>&, Eigen::Index = 1) const override {
    switch (k_) {
      case ActivationKind::Relu: out = in.cwiseMax(S(0)); break;
      case ActivationKind::Tanh: out = in.array().tanh().matrix(); break;
      case ActivationKind::Linear: out = in; break;
    }
  }
  void backward(const Seq<S>& in, const Seq<S>& dout, const Cache<S>&, Seq<S>& din,
                std::vector<Seq<S>>&, Eigen::Index = 1) const override {
    switch (k_) {
      case ActivationKind::Relu: din = (in.array() > S(0)).select(dout, S(0)); break;
      case ActivationKind::Tanh: din = dout.array() * (S(1) - in.array().tanh().square()); break;
      case ActivationKind::Linear: din = dout; break;
    }
  }
  std::vector<Seq<S>*> weights() override { return {}; }

 private:
  ActivationKind k_;
};

// Compiled once, in instantiations.cpp, for the two scalars in use.
extern template class Activation<float>;
extern template class Activation<double>;

}  // namespace mechsynth::surrogate
