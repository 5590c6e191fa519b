// Weight initialisation as Keras does it by default: Glorot-uniform kernels
// (limit sqrt(6 / (fan_in + fan_out))), orthogonal recurrent kernels, zero
// biases. Seeded.
#pragma once

#include <random>

#include <Eigen/QR>

#include "mechsynth/surrogate/sequential.hpp"

namespace mechsynth::surrogate {

template <class S>
void glorotUniform(Seq<S>& w, double fanIn, double fanOut, std::mt19937_64& rng) {
  const double limit = std::sqrt(6.0 / (fanIn + fanOut));
  std::uniform_real_distribution<double> u(-limit, limit);
  for (Eigen::Index k = 0; k < w.size(); ++k) w.data()[k] = static_cast<S>(u(rng));
}

/// Rows (or columns, whichever are fewer) orthonormal.
template <class S>
void orthogonal(Seq<S>& w, std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  const Eigen::Index r = w.rows(), c = w.cols();
  Eigen::MatrixXd a(std::max(r, c), std::min(r, c));
  for (Eigen::Index k = 0; k < a.size(); ++k) a.data()[k] = n(rng);
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(a);
  Eigen::MatrixXd q = qr.householderQ() * Eigen::MatrixXd::Identity(a.rows(), a.cols());
  // sign fix as in Keras: q *= sign(diag(R))
  const Eigen::MatrixXd R = qr.matrixQR().topRows(a.cols()).template triangularView<Eigen::Upper>();
  for (Eigen::Index k = 0; k < q.cols(); ++k)
    if (R(k, k) < 0) q.col(k) = -q.col(k);
  const Eigen::MatrixXd out = r < c ? Eigen::MatrixXd(q.transpose()) : q;
  w = out.cast<S>();
}

/// The paper network's weights, initialised from `seed`.
template <class S>
void initialisePaperNetwork(Sequential<S>& net, const PaperNetworkOptions& o, uint64_t seed) {
  std::mt19937_64 rng(seed);
  auto w = net.weights();  // conv D, P, b; dense... in layer order
  // SeparableConv1D: depthwise (K, C, 1), pointwise (1, C, F)
  glorotUniform(*w[0], o.kernel * o.channels, o.kernel, rng);
  glorotUniform(*w[1], o.channels, o.filters, rng);
  w[2]->setZero();
  // GRU 1 and 2: W glorot, U orthogonal, biases zero
  glorotUniform(*w[3], o.filters, 3 * o.gru1, rng);
  orthogonal(*w[4], rng);
  w[5]->setZero();
  glorotUniform(*w[6], o.gru1, 3 * o.gru2, rng);
  orthogonal(*w[7], rng);
  w[8]->setZero();
  // Dense
  glorotUniform(*w[9], o.gru2, o.outputs, rng);
  w[10]->setZero();
}

}  // namespace mechsynth::surrogate
