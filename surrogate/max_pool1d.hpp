// MaxPool1D, 'valid': out[t, c] = max_j in[t pool + j, c], j < pool.
#pragma once

#include "surrogate/layer.hpp"

namespace mechsynth::surrogate {

template <class S>
class MaxPool1D final : public Layer<S> {
 public:
  explicit MaxPool1D(int pool) : pool_(pool) {}
  std::string name() const override { return "MaxPool1D(" + std::to_string(pool_) + ")"; }
  std::pair<int, int> outputShape(int steps, int channels) const override { return {steps / pool_, channels}; }
  void forward(const Seq<S>& in, Seq<S>& out, Cache<S>& cache) const override {
    const Eigen::Index T = in.rows() / pool_, C = in.cols();
    out.resize(T, C);
    cache.m.resize(1);
    Seq<S>& arg = cache.m[0];  // the winning row of each output (small integers, exact in S)
    arg.resize(T, C);
    for (Eigen::Index t = 0; t < T; ++t)
      for (Eigen::Index c = 0; c < C; ++c) {
        Eigen::Index best = t * pool_;
        for (Eigen::Index j = 1; j < pool_; ++j)
          if (in(t * pool_ + j, c) > in(best, c)) best = t * pool_ + j;
        out(t, c) = in(best, c);
        arg(t, c) = static_cast<S>(best);
      }
  }
  void backward(const Seq<S>& in, const Seq<S>& dout, const Cache<S>& cache, Seq<S>& din,
                std::vector<Seq<S>>&) const override {
    din.setZero(in.rows(), in.cols());
    const Seq<S>& arg = cache.m[0];
    for (Eigen::Index t = 0; t < dout.rows(); ++t)
      for (Eigen::Index c = 0; c < dout.cols(); ++c) din(static_cast<Eigen::Index>(arg(t, c)), c) += dout(t, c);
  }
  std::vector<Seq<S>*> weights() override { return {}; }

 private:
  int pool_;
};

}  // namespace mechsynth::surrogate
