// Dense: out = in W + b, row by row (W: in x units, b: 1 x units).
#pragma once

#include "mechsynth/surrogate/layer.hpp"

namespace mechsynth::surrogate {

template <class S>
class Dense final : public Layer<S> {
 public:
  Dense(int inputs, int units) : W_(Seq<S>::Zero(inputs, units)), b_(Seq<S>::Zero(1, units)) {}
  std::string name() const override { return "Dense(" + std::to_string(W_.cols()) + ")"; }
  std::pair<int, int> outputShape(int steps, int) const override { return {steps, static_cast<int>(W_.cols())}; }
  void forward(const Seq<S>& in, Seq<S>& out, Cache<S>&, Eigen::Index = 1) const override {
    out = in * W_;
    out.rowwise() += b_.row(0);
  }
  void backward(const Seq<S>& in, const Seq<S>& dout, const Cache<S>&, Seq<S>& din,
                std::vector<Seq<S>>& g, Eigen::Index = 1) const override {
    din = dout * W_.transpose();
    g[0] += in.transpose() * dout;
    g[1] += dout.colwise().sum();
  }
  std::vector<Seq<S>*> weights() override { return {&W_, &b_}; }

 private:
  Seq<S> W_, b_;
};

// Compiled once, in instantiations.cpp, for the two scalars in use.
extern template class Dense<float>;
extern template class Dense<double>;

}  // namespace mechsynth::surrogate
