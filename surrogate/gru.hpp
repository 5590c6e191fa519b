// GRU as Keras builds it by default (reset_after = true, tanh, sigmoid):
//   [xz xr xh] = x_t W + b_in,  [uz ur uh] = h_{t-1} U + b_rec,
//   z = sigmoid(xz + uz), r = sigmoid(xr + ur), c = tanh(xh + r * uh),
//   h_t = z * h_{t-1} + (1 - z) * c,   h_{-1} = 0,
// with W: in x 3u, U: u x 3u, b: 2 x 3u (row 0 input, row 1 recurrent bias),
// gate blocks in Keras' order z, r, h. Returns every h_t or only the last.
#pragma once

#include <cmath>

#include "surrogate/layer.hpp"

namespace mechsynth::surrogate {

template <class S>
class GRU final : public Layer<S> {
 public:
  GRU(int inputs, int units, bool sequences)
      : u_(units),
        sequences_(sequences),
        W_(Seq<S>::Zero(inputs, 3 * units)),
        U_(Seq<S>::Zero(units, 3 * units)),
        b_(Seq<S>::Zero(2, 3 * units)) {}
  std::string name() const override {
    return "GRU(" + std::to_string(u_) + (sequences_ ? ", sequences)" : ", last)");
  }
  std::pair<int, int> outputShape(int steps, int) const override { return {sequences_ ? steps : 1, u_}; }

  // cache: H (T+1 x u, row 0 = h_{-1}), Z, R, C, UH (T x u)
  void forward(const Seq<S>& in, Seq<S>& out, Cache<S>& cache) const override {
    const Eigen::Index T = in.rows(), u = u_;
    cache.m.resize(5);
    Seq<S>&H = cache.m[0], &Z = cache.m[1], &R = cache.m[2], &C = cache.m[3], &UH = cache.m[4];
    H.setZero(T + 1, u);
    Z.resize(T, u), R.resize(T, u), C.resize(T, u), UH.resize(T, u);
    Seq<S> X = in * W_;  // all input projections at once
    X.rowwise() += b_.row(0);
    Eigen::Matrix<S, 1, Eigen::Dynamic> hu(3 * u);
    for (Eigen::Index t = 0; t < T; ++t) {
      hu.noalias() = H.row(t) * U_;
      hu += b_.row(1);
      for (Eigen::Index j = 0; j < u; ++j) {
        const S z = sigmoid(X(t, j) + hu(j)), r = sigmoid(X(t, u + j) + hu(u + j));
        const S c = std::tanh(X(t, 2 * u + j) + r * hu(2 * u + j));
        Z(t, j) = z, R(t, j) = r, C(t, j) = c, UH(t, j) = hu(2 * u + j);
        H(t + 1, j) = z * H(t, j) + (S(1) - z) * c;
      }
    }
    out = sequences_ ? Seq<S>(H.bottomRows(T)) : Seq<S>(H.bottomRows(1));
  }

  void backward(const Seq<S>& in, const Seq<S>& dout, const Cache<S>& cache, Seq<S>& din,
                std::vector<Seq<S>>& g) const override {
    const Seq<S>&H = cache.m[0], &Z = cache.m[1], &R = cache.m[2], &C = cache.m[3], &UH = cache.m[4];
    const Eigen::Index T = in.rows(), u = u_;
    Seq<S> dX(T, 3 * u);  // d(pre-activations) of the input projections
    Eigen::Matrix<S, 1, Eigen::Dynamic> dh = Eigen::Matrix<S, 1, Eigen::Dynamic>::Zero(u), dhu(3 * u);
    for (Eigen::Index t = T - 1; t >= 0; --t) {
      if (sequences_) dh += dout.row(t);
      else if (t == T - 1) dh += dout.row(0);
      for (Eigen::Index j = 0; j < u; ++j) {
        const S z = Z(t, j), r = R(t, j), c = C(t, j);
        const S dz = dh(j) * (H(t, j) - c), dc = dh(j) * (S(1) - z);
        const S dah = dc * (S(1) - c * c);
        const S daz = dz * z * (S(1) - z), dar = dah * UH(t, j) * r * (S(1) - r);
        dX(t, j) = daz, dX(t, u + j) = dar, dX(t, 2 * u + j) = dah;
        dhu(j) = daz, dhu(u + j) = dar, dhu(2 * u + j) = dah * r;
      }
      g[1].noalias() += H.row(t).transpose() * dhu;
      g[2].row(1) += dhu;
      dh = dh.cwiseProduct(Z.row(t)) + dhu * U_.transpose();
    }
    g[0].noalias() += in.transpose() * dX;
    g[2].row(0) += dX.colwise().sum();
    din = dX * W_.transpose();
  }
  std::vector<Seq<S>*> weights() override { return {&W_, &U_, &b_}; }

 private:
  static S sigmoid(S x) { return S(1) / (S(1) + std::exp(-x)); }
  int u_;
  bool sequences_;
  Seq<S> W_, U_, b_;
};

}  // namespace mechsynth::surrogate
