// SeparableConv1D with 'valid' padding, stride 1, depth multiplier 1:
// a depthwise convolution (one kernel of `kernel` taps per channel),
//   y[t, c] = sum_k in[t + k, c] D[k, c],   t = 0 .. T - kernel,
// then a pointwise one, out = y P + b (P: channels x filters). In a batch
// (rows t n + b) tap k of every sample is the same shift by k n rows.
#pragma once

#include "mechsynth/surrogate/layer.hpp"

namespace mechsynth::surrogate {

template <class S>
class SeparableConv1D final : public Layer<S> {
 public:
  SeparableConv1D(int channels, int filters, int kernel)
      : D_(Seq<S>::Zero(kernel, channels)), P_(Seq<S>::Zero(channels, filters)), b_(Seq<S>::Zero(1, filters)) {}
  std::string name() const override {
    return "SeparableConv1D(" + std::to_string(P_.cols()) + ", " + std::to_string(D_.rows()) + ")";
  }
  std::pair<int, int> outputShape(int steps, int) const override {
    return {steps - static_cast<int>(D_.rows()) + 1, static_cast<int>(P_.cols())};
  }
  void forward(const Seq<S>& in, Seq<S>& out, Cache<S>& cache, Eigen::Index n = 1) const override {
    const Eigen::Index K = D_.rows(), rows = (in.rows() / n - K + 1) * n;
    cache.m.resize(1);
    Seq<S>& y = cache.m[0];
    y.setZero(rows, in.cols());
    for (Eigen::Index k = 0; k < K; ++k)
      y += (in.middleRows(k * n, rows).array().rowwise() * D_.row(k).array()).matrix();
    out.noalias() = y * P_;
    out.rowwise() += b_.row(0);
  }
  void backward(const Seq<S>& in, const Seq<S>& dout, const Cache<S>& cache, Seq<S>& din,
                std::vector<Seq<S>>& g, Eigen::Index n = 1) const override {
    const Seq<S>& y = cache.m[0];
    const Eigen::Index K = D_.rows(), rows = y.rows();
    g[1].noalias() += y.transpose() * dout;
    g[2] += dout.colwise().sum();
    cache.scratch.resize(1);
    Seq<S>& dy = cache.scratch[0];
    dy.noalias() = dout * P_.transpose();
    din.setZero(in.rows(), in.cols());
    for (Eigen::Index k = 0; k < K; ++k) {
      g[0].row(k) += (in.middleRows(k * n, rows).array() * dy.array()).colwise().sum().matrix();
      din.middleRows(k * n, rows) += (dy.array().rowwise() * D_.row(k).array()).matrix();
    }
  }
  std::vector<Seq<S>*> weights() override { return {&D_, &P_, &b_}; }

 private:
  Seq<S> D_, P_, b_;
};

// Compiled once, in instantiations.cpp, for the two scalars in use.
extern template class SeparableConv1D<float>;
extern template class SeparableConv1D<double>;

}  // namespace mechsynth::surrogate
