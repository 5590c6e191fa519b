// Every layer's input and weight gradients against central differences (in
// double), hand-computed forward values, and the paper network's size and
// whole-network gradient.
#include <doctest/doctest.h>

#include <random>

#include "mechsynth/surrogate/sequential.hpp"

using namespace mechsynth::surrogate;
using D = double;

namespace {

void randomize(Seq<D>& m, std::mt19937_64& rng, double scale = 0.5) {
  std::uniform_real_distribution<double> u(-scale, scale);
  for (Eigen::Index k = 0; k < m.size(); ++k) m.data()[k] = u(rng);
}

// loss = sum(out .* G); returns the largest relative error of the analytic
// gradients (input and every weight) against central differences.
double gradientError(Layer<D>& layer, Seq<D> in, std::mt19937_64& rng, Eigen::Index n = 1) {
  for (auto* w : layer.weights()) randomize(*w, rng);
  Seq<D> out;
  Cache<D> cache;
  layer.forward(in, out, cache, n);
  Seq<D> G(out.rows(), out.cols());
  randomize(G, rng, 1.0);
  Seq<D> din;
  std::vector<Seq<D>> grads;
  for (auto* w : layer.weights()) grads.push_back(Seq<D>::Zero(w->rows(), w->cols()));
  layer.backward(in, G, cache, din, grads, n);
  auto loss = [&] {
    Seq<D> o;
    Cache<D> c;
    layer.forward(in, o, c, n);
    return (o.array() * G.array()).sum();
  };
  double worst = 0.0;
  auto check = [&](Seq<D>& x, const Seq<D>& analytic) {
    for (Eigen::Index k = 0; k < x.size(); ++k) {
      const double keep = x.data()[k], h = 1e-6;
      x.data()[k] = keep + h;
      const double lp = loss();
      x.data()[k] = keep - h;
      const double lm = loss();
      x.data()[k] = keep;
      const double fd = (lp - lm) / (2 * h);
      worst = std::max(worst, std::abs(fd - analytic.data()[k]) / std::max(1.0, std::abs(fd)));
    }
  };
  check(in, din);
  const auto ws = layer.weights();
  for (size_t k = 0; k < ws.size(); ++k) check(*ws[k], grads[k]);
  return worst;
}

}  // namespace

TEST_CASE("layer gradients agree with central differences (double, 1e-7)") {
  std::mt19937_64 rng(1);
  Seq<D> x(12, 3);
  randomize(x, rng, 1.0);
  Dense<D> dense(3, 4);
  CHECK(gradientError(dense, x, rng) < 1e-7);
  SeparableConv1D<D> conv(3, 5, 4);
  CHECK(gradientError(conv, x, rng) < 1e-7);
  MaxPool1D<D> pool(2);
  CHECK(gradientError(pool, x, rng) < 1e-7);
  Activation<D> relu(ActivationKind::Relu), th(ActivationKind::Tanh);
  CHECK(gradientError(relu, x, rng) < 1e-7);
  CHECK(gradientError(th, x, rng) < 1e-7);
  GRU<D> seq(3, 4, true), last(3, 4, false);
  CHECK(gradientError(seq, x, rng) < 1e-7);
  CHECK(gradientError(last, x, rng) < 1e-7);
  // the same 12 rows as a batch of 3 samples of 4 instants
  for (Layer<D>* l : std::initializer_list<Layer<D>*>{&dense, &conv, &pool, &relu, &seq, &last}) {
    CAPTURE(l->name());
    CHECK(gradientError(*l, x, rng, 3) < 1e-7);
  }
}

TEST_CASE("a batch is its samples side by side: same outputs, gradients summed (1e-12)") {
  PaperNetworkOptions o;
  o.steps = 40;
  auto net = paperNetwork<D>(o);
  std::mt19937_64 rng(5);
  for (auto* w : net.weights()) randomize(*w, rng, 0.3);
  const Eigen::Index n = 3, T = o.steps;
  std::vector<Seq<D>> xs(n), gs(n);
  Seq<D> batch(T * n, 2), G(n, 6);
  for (Eigen::Index b = 0; b < n; ++b) {
    xs[b].resize(T, 2), gs[b].resize(1, 6);
    randomize(xs[b], rng, 1.0), randomize(gs[b], rng, 1.0);
    for (Eigen::Index t = 0; t < T; ++t) batch.row(t * n + b) = xs[b].row(t);
    G.row(b) = gs[b];
  }
  Trace<D> tb;
  net.forward(batch, tb, n);
  auto gb = net.zeroGradients(), g1 = net.zeroGradients();
  net.backward(tb, G, gb, n);
  double out = 0, grad = 0;
  for (Eigen::Index b = 0; b < n; ++b) {
    Trace<D> t;
    net.forward(xs[b], t);
    out = std::max(out, (t.output - tb.output.row(b)).cwiseAbs().maxCoeff());
    net.backward(t, gs[b], g1);
  }
  for (size_t k = 0; k < gb.size(); ++k)
    for (size_t j = 0; j < gb[k].size(); ++j) grad = std::max(grad, (gb[k][j] - g1[k][j]).cwiseAbs().maxCoeff());
  CHECK(out < 1e-12);
  CHECK(grad < 1e-12);
}

TEST_CASE("forward passes against hand-computed values") {
  Dense<D> d(2, 1);
  *d.weights()[0] << 2, -1;
  *d.weights()[1] << 0.5;
  Seq<D> x(1, 2), y;
  x << 3, 4;
  Cache<D> c;
  d.forward(x, y, c);
  CHECK(y(0, 0) == doctest::Approx(2 * 3 - 4 + 0.5));

  SeparableConv1D<D> conv(1, 1, 2);  // depthwise [1, -1], pointwise 3, bias 1
  *conv.weights()[0] << 1, -1;
  *conv.weights()[1] << 3;
  *conv.weights()[2] << 1;
  Seq<D> s(4, 1);
  s << 1, 4, 9, 16;
  conv.forward(s, y, c);
  REQUIRE(y.rows() == 3);
  CHECK(y(0, 0) == doctest::Approx(3 * (1 - 4) + 1));
  CHECK(y(2, 0) == doctest::Approx(3 * (9 - 16) + 1));

  MaxPool1D<D> pool(2);
  pool.forward(s, y, c);
  CHECK(y.rows() == 2);
  CHECK(y(1, 0) == 16);

  // one GRU unit, one step, from h = 0: h = (1 - z) c
  GRU<D> g(1, 1, false);
  *g.weights()[0] << 0.5, -0.3, 0.8;  // W: z, r, h
  *g.weights()[2] << 0.1, 0.2, -0.1, 0.0, 0.0, 0.3;  // b_in, b_rec
  Seq<D> one(1, 1);
  one << 2.0;
  g.forward(one, y, c);
  const double z = 1 / (1 + std::exp(-(0.5 * 2 + 0.1))), r = 1 / (1 + std::exp(-(-0.3 * 2 + 0.2)));
  const double cc = std::tanh(0.8 * 2 - 0.1 + r * 0.3);
  CHECK(y(0, 0) == doctest::Approx((1 - z) * cc).epsilon(1e-14));
}

TEST_CASE("the paper network has 22,960 weights and a correct whole-network gradient") {
  Sequential<float> paper = paperNetwork<float>();
  CHECK(paper.parameterCount() == 22960);
  // the whole chain in double on a shorter input
  PaperNetworkOptions o;
  o.steps = 24;
  o.filters = 4;
  o.gru1 = 5;
  o.gru2 = 3;
  Sequential<D> net = paperNetwork<D>(o);
  std::mt19937_64 rng(3);
  for (auto* w : net.weights()) randomize(*w, rng);
  Seq<D> x(24, 2);
  randomize(x, rng, 1.0);
  Trace<D> tr;
  net.forward(x, tr);
  REQUIRE(tr.output.rows() == 1);
  REQUIRE(tr.output.cols() == 6);
  Seq<D> G(1, 6);
  randomize(G, rng, 1.0);
  auto grads = net.zeroGradients();
  net.backward(tr, G, grads);
  auto loss = [&] {
    Trace<D> t;
    net.forward(x, t);
    return (t.output.array() * G.array()).sum();
  };
  double worst = 0.0;
  size_t layer = 0, slot = 0;
  std::vector<std::pair<size_t, size_t>> where;
  for (size_t k = 0; k < net.size(); ++k)
    for (size_t j = 0; j < grads[k].size(); ++j) where.emplace_back(k, j);
  const auto ws = net.weights();
  for (size_t w = 0; w < ws.size(); ++w) {
    std::tie(layer, slot) = where[w];
    for (Eigen::Index k = 0; k < ws[w]->size(); k += 3) {
      const double keep = ws[w]->data()[k], h = 1e-6;
      ws[w]->data()[k] = keep + h;
      const double lp = loss();
      ws[w]->data()[k] = keep - h;
      const double lm = loss();
      ws[w]->data()[k] = keep;
      const double fd = (lp - lm) / (2 * h);
      worst = std::max(worst, std::abs(fd - grads[layer][slot].data()[k]) / std::max(1.0, std::abs(fd)));
    }
  }
  MESSAGE("whole network: max relative gradient error " << worst);
  CHECK(worst < 1e-6);
}
