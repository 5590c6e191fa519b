// GRU as Keras builds it by default (reset_after = true, tanh, sigmoid):
//   [xz xr xh] = x_t W + b_in,  [uz ur uh] = h_{t-1} U + b_rec,
//   z = sigmoid(xz + uz), r = sigmoid(xr + ur), c = tanh(xh + r * uh),
//   h_t = z * h_{t-1} + (1 - z) * c,   h_{-1} = 0,
// with W: in x 3u, U: u x 3u, b: 2 x 3u (row 0 input, row 1 recurrent bias),
// gate blocks in Keras' order z, r, h. Returns every h_t or only the last.
// A batch walks its n samples in lockstep: each instant is one n x u block,
// so the recurrent product is a matrix product and the gates vectorise.
#pragma once

#include "mechsynth/surrogate/layer.hpp"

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

  // cache: H ((T+1) n x u, first block = h_{-1}), Z, R, C, UH (T n x u)
  void forward(const Seq<S>& in, Seq<S>& out, Cache<S>& cache, Eigen::Index n = 1) const override {
    const Eigen::Index T = in.rows() / n, u = u_;
    cache.m.resize(5);
    Seq<S>&H = cache.m[0], &Z = cache.m[1], &R = cache.m[2], &C = cache.m[3], &UH = cache.m[4];
    H.resize((T + 1) * n, u);
    H.topRows(n).setZero();
    Z.resize(T * n, u), R.resize(T * n, u), C.resize(T * n, u), UH.resize(T * n, u);
    cache.scratch.resize(4);  // X, hu; backward's dX, dHU
    Seq<S>& X = cache.scratch[0];  // all input projections at once
    X.noalias() = in * W_;
    X.rowwise() += b_.row(0);
    Seq<S>& hu = cache.scratch[1];
    hu.resize(n, 3 * u);
    for (Eigen::Index t = 0; t < T; ++t) {
      const Eigen::Index r0 = t * n;
      hu.noalias() = H.middleRows(r0, n) * U_;
      hu.rowwise() += b_.row(1);
      const auto x = X.middleRows(r0, n);
      auto z = Z.middleRows(r0, n).array(), r = R.middleRows(r0, n).array(), c = C.middleRows(r0, n).array();
      z = (x.leftCols(u) + hu.leftCols(u)).array().logistic();
      r = (x.middleCols(u, u) + hu.middleCols(u, u)).array().logistic();
      UH.middleRows(r0, n) = hu.rightCols(u);
      c = (x.rightCols(u).array() + r * hu.rightCols(u).array()).tanh();
      H.middleRows(r0 + n, n).array() = z * H.middleRows(r0, n).array() + (S(1) - z) * c;
    }
    if (sequences_) out = H.bottomRows(T * n);
    else out = H.bottomRows(n);
  }

  void backward(const Seq<S>& in, const Seq<S>& dout, const Cache<S>& cache, Seq<S>& din,
                std::vector<Seq<S>>& g, Eigen::Index n = 1) const override {
    const Seq<S>&H = cache.m[0], &Z = cache.m[1], &R = cache.m[2], &C = cache.m[3], &UH = cache.m[4];
    const Eigen::Index T = in.rows() / n, u = u_;
    // d(pre-activations) of the input and the recurrent projections
    cache.scratch.resize(4);
    Seq<S>&dX = cache.scratch[2], &dHU = cache.scratch[3];
    dX.resize(T * n, 3 * u), dHU.resize(T * n, 3 * u);
    Seq<S> dh = Seq<S>::Zero(n, u), dz(n, u), dc(n, u);
    for (Eigen::Index t = T - 1; t >= 0; --t) {
      const Eigen::Index r0 = t * n;
      if (sequences_) dh += dout.middleRows(r0, n);
      else if (t == T - 1) dh += dout;
      const auto z = Z.middleRows(r0, n).array(), r = R.middleRows(r0, n).array(), c = C.middleRows(r0, n).array();
      dz.array() = dh.array() * (H.middleRows(r0, n).array() - c);
      dc.array() = dh.array() * (S(1) - z) * (S(1) - c * c);  // d(candidate pre-activation)
      auto dx = dX.middleRows(r0, n);
      auto dhu = dHU.middleRows(r0, n);
      dx.leftCols(u).array() = dz.array() * z * (S(1) - z);
      dx.middleCols(u, u).array() = dc.array() * UH.middleRows(r0, n).array() * r * (S(1) - r);
      dx.rightCols(u) = dc;
      dhu.leftCols(2 * u) = dx.leftCols(2 * u);
      dhu.rightCols(u).array() = dc.array() * r;
      dh.array() *= z;
      dh.noalias() += dhu * U_.transpose();
    }
    g[1].noalias() += H.topRows(T * n).transpose() * dHU;
    g[2].row(1) += dHU.colwise().sum();
    g[0].noalias() += in.transpose() * dX;
    g[2].row(0) += dX.colwise().sum();
    din.noalias() = dX * W_.transpose();
  }
  std::vector<Seq<S>*> weights() override { return {&W_, &U_, &b_}; }

 private:
  int u_;
  bool sequences_;
  Seq<S> W_, U_, b_;
};

// Compiled once, in instantiations.cpp, for the two scalars in use.
extern template class GRU<float>;
extern template class GRU<double>;

}  // namespace mechsynth::surrogate
