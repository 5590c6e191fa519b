// MaxPool1D, 'valid': out[t, c] = max_j in[t pool + j, c], j < pool
// (in a batch, row t n + b of the output from rows (t pool + j) n + b).
#pragma once

#include "mechsynth/surrogate/layer.hpp"

namespace mechsynth::surrogate {

template <class S>
class MaxPool1D final : public Layer<S> {
 public:
  explicit MaxPool1D(int pool) : pool_(pool) {}
  std::string name() const override { return "MaxPool1D(" + std::to_string(pool_) + ")"; }
  std::pair<int, int> outputShape(int steps, int channels) const override { return {steps / pool_, channels}; }
  void forward(const Seq<S>& in, Seq<S>& out, Cache<S>& cache, Eigen::Index n = 1) const override {
    const Eigen::Index T = in.rows() / n / pool_, C = in.cols();
    out.resize(T * n, C);
    cache.m.resize(1);
    Seq<S>& arg = cache.m[0];  // the winning input row of each output (integers < 2^24, exact in S)
    arg.resize(T * n, C);
    for (Eigen::Index t = 0; t < T; ++t)
      for (Eigen::Index b = 0; b < n; ++b)
        for (Eigen::Index c = 0; c < C; ++c) {
          Eigen::Index best = t * pool_ * n + b;
          for (Eigen::Index j = 1; j < pool_; ++j) {
            const Eigen::Index row = (t * pool_ + j) * n + b;
            if (in(row, c) > in(best, c)) best = row;
          }
          out(t * n + b, c) = in(best, c);
          arg(t * n + b, c) = static_cast<S>(best);
        }
  }
  void backward(const Seq<S>& in, const Seq<S>& dout, const Cache<S>& cache, Seq<S>& din,
                std::vector<Seq<S>>&, Eigen::Index = 1) const override {
    din.setZero(in.rows(), in.cols());
    const Seq<S>& arg = cache.m[0];
    for (Eigen::Index r = 0; r < dout.rows(); ++r)
      for (Eigen::Index c = 0; c < dout.cols(); ++c) din(static_cast<Eigen::Index>(arg(r, c)), c) += dout(r, c);
  }
  std::vector<Seq<S>*> weights() override { return {}; }

 private:
  int pool_;
};

// Compiled once, in instantiations.cpp, for the two scalars in use.
extern template class MaxPool1D<float>;
extern template class MaxPool1D<double>;

}  // namespace mechsynth::surrogate
