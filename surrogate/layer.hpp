// Layers of the inverse network. A layer holds only its weights; forward
// and backward are const and keep what backward needs in a per-call Cache,
// so one network serves many threads (one cache per sample).
//
// Layout: a sample is a sequence, time x channels, row-major (channels of one
// instant contiguous), so the recurrent layers walk rows. A batch of n
// samples interleaves them time-major: row t n + b is instant t of sample b,
// so one instant of the whole batch is a contiguous n x channels block and
// the recurrent products become matrix-matrix products. A vector is a
// 1 x channels sequence. Scalar S is float for training and double for the
// gradient checks.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace mechsynth::surrogate {

template <class S>
using Seq = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// What forward keeps for backward (its meaning is the layer's own), and
/// scratch arrays that forward and backward reuse from call to call (one
/// cache per thread, so large temporaries are not reallocated, and
/// page-faulted in, on every batch).
template <class S>
struct Cache {
  std::vector<Seq<S>> m;
  mutable std::vector<Seq<S>> scratch;
};

template <class S>
class Layer {
 public:
  virtual ~Layer() = default;
  virtual std::string name() const = 0;
  /// The output shape for an input of `steps` x `channels`.
  virtual std::pair<int, int> outputShape(int steps, int channels) const = 0;
  /// `in` holds a batch of n samples (rows = steps x n, see above).
  virtual void forward(const Seq<S>& in, Seq<S>& out, Cache<S>& cache, Eigen::Index n = 1) const = 0;
  /// din = dL/din and grads (same layout as weights(), added to) from dout = dL/dout.
  virtual void backward(const Seq<S>& in, const Seq<S>& dout, const Cache<S>& cache, Seq<S>& din,
                        std::vector<Seq<S>>& grads, Eigen::Index n = 1) const = 0;
  /// The trainable arrays.
  virtual std::vector<Seq<S>*> weights() = 0;
  std::vector<const Seq<S>*> weights() const {
    std::vector<const Seq<S>*> w;
    for (auto* p : const_cast<Layer*>(this)->weights()) w.push_back(p);
    return w;
  }
  long parameterCount() const {
    long n = 0;
    for (const auto* w : weights()) n += w->size();
    return n;
  }
};

}  // namespace mechsynth::surrogate
