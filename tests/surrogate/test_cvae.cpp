// The conditional VAE head (cvae.hpp): the reparameterised gradient of its
// ELBO against central differences (20 random heads), its latent points
// against the normal quantile, its noise fixed by the sample; a network
// trained on a two-answer problem decodes both answers where a regression
// returns their average; the model file keeps both halves.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "scratch_folder.hpp"
#include "two_answers.hpp"
#include "mechsynth/surrogate/cvae.hpp"
#include "mechsynth/surrogate/model_file.hpp"
#include "mechsynth/surrogate/trainer.hpp"

using namespace mechsynth::surrogate;

// The ELBO of one sample with a linear decoder u_hat = A z + c, as a function
// of the encoder's outputs: what cvaeEncoderGradient differentiates.
TEST_CASE("CVAE ELBO: the reparameterised gradient against central differences (20 random heads)") {
  std::mt19937_64 rng(9);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    const int Z = 1 + trial % 3, D = 1 + trial % 4;
    std::vector<float> enc(static_cast<size_t>(2 * Z));
    for (auto& v : enc) v = static_cast<float>(0.5 * n(rng));
    std::vector<double> e(static_cast<size_t>(Z)), u(static_cast<size_t>(D)), A(static_cast<size_t>(D * Z)), c(static_cast<size_t>(D));
    for (auto& v : e) v = n(rng);
    for (auto& v : u) v = 0.5 + 0.2 * n(rng);
    for (auto& v : A) v = 0.1 * n(rng);
    for (auto& v : c) v = 0.5 + 0.1 * n(rng);
    auto elbo = [&](const std::vector<float>& x, std::vector<float>* dz, std::vector<double>* dDec) {
      std::vector<float> z(static_cast<size_t>(Z)), dec(static_cast<size_t>(D));
      cvaeLatent(Z, x.data(), e.data(), z.data());
      for (int d = 0; d < D; ++d) {
        double s = c[static_cast<size_t>(d)];
        for (int j = 0; j < Z; ++j) s += A[static_cast<size_t>(d * Z + j)] * z[static_cast<size_t>(j)];
        dec[static_cast<size_t>(d)] = static_cast<float>(s);
      }
      std::vector<double> g(static_cast<size_t>(D));
      const CvaeLoss l = cvaeLoss(Z, x.data(), D, dec.data(), u.data(), g.data());
      if (dz) {  // dL/dz = A^T dL/du_hat
        dz->assign(static_cast<size_t>(Z), 0.0f);
        for (int j = 0; j < Z; ++j)
          for (int d = 0; d < D; ++d) (*dz)[static_cast<size_t>(j)] += static_cast<float>(A[static_cast<size_t>(d * Z + j)] * g[static_cast<size_t>(d)]);
      }
      if (dDec) *dDec = g;
      return l.reconstruction + l.kl;
    };
    std::vector<float> dz, grad(static_cast<size_t>(2 * Z));
    elbo(enc, &dz, nullptr);
    cvaeEncoderGradient(Z, enc.data(), e.data(), dz.data(), 1.0, grad.data());
    for (size_t j = 0; j < enc.size(); ++j) {
      std::vector<float> up = enc, down = enc;
      const float h = 1e-2f;
      up[j] += h, down[j] -= h;
      const double fd = (elbo(up, nullptr, nullptr) - elbo(down, nullptr, nullptr)) / (2.0 * static_cast<double>(h));
      CHECK(static_cast<double>(grad[j]) == doctest::Approx(fd).epsilon(5e-3).scale(1.0));
    }
  }
}

TEST_CASE("CVAE latents and noise: the prior's mode first, normal quantiles, fixed by the sample") {
  const auto z = cvaeLatents(2, 9);
  REQUIRE(z.size() == 9);
  CHECK(z[0] == std::vector<double>{0.0, 0.0});
  // Halton 2 and 3 in base 2 are 1/4 and 3/4 (quantiles -+0.6744897502), in base 3 2/3 and 1/9
  CHECK(z[1][0] == doctest::Approx(-0.6744897502).epsilon(1e-8));
  CHECK(z[2][0] == doctest::Approx(0.6744897502).epsilon(1e-8));
  CHECK(z[1][1] == doctest::Approx(0.4307272993).epsilon(1e-8));
  CHECK(z[2][1] == doctest::Approx(-1.2206403488).epsilon(1e-8));
  CHECK(cvaeNoise(1, 2, 3, 0) == cvaeNoise(1, 2, 3, 0));
  CHECK(cvaeNoise(1, 2, 3, 0) != cvaeNoise(1, 2, 4, 0));
  // the draws are standard normal: mean and variance of 20,000
  double s = 0, q = 0;
  for (int i = 0; i < 20000; ++i) {
    const double v = cvaeNoise(7, 1, i, 0);
    s += v, q += v * v;
  }
  CHECK(s / 20000 == doctest::Approx(0.0).scale(1.0).epsilon(0.03));
  CHECK(q / 20000 == doctest::Approx(1.0).epsilon(0.04));
}

TEST_CASE("CVAE network: two answers to one input are both decoded, where a regression averages them") {
  const mechsynth::testing::TwoAnswers problem;
  const std::vector<float>& input = problem.input;
  auto trained = [&](uint64_t seed) {
    return problem.trained(kCvaeFeatures, [](SurrogateModel& m) { m.makeCvae({1, 16, 9}); }, seed);
  };
  for (uint64_t seed : {3, 4, 5}) {
    INFO("seed " << seed);
    const auto c = predictCandidates(trained(seed), input.data());
    REQUIRE(c.size() == 9);
    // both answers decoded, and most candidates on one (a regression gives 0.5); the prior's mode
    // falls between them: one Gaussian prior over two answers has a transition where they meet
    int at02 = 0, at08 = 0;
    for (const auto& p : c) at02 += std::abs(p[0] - 0.2) < 0.05, at08 += std::abs(p[0] - 0.8) < 0.05;
    std::string all;
    for (const auto& p : c) all += std::to_string(p[0]) + " ";
    INFO("candidates " << all);
    CHECK(at02 >= 1);
    CHECK(at08 >= 1);
    CHECK(at02 + at08 >= 5);
  }
  const SurrogateModel cvae = trained(3);
  const auto c = predictCandidates(cvae, input.data());
  const auto dir = mechsynth::testing::scratchFolder("mechsynth_cvae");
  saveModel((dir / "c.msnet").string(), cvae);
  const SurrogateModel back = loadModel((dir / "c.msnet").string());
  CHECK(back.cvae.latent == 1);
  CHECK(back.cvae.candidates == 9);
  CHECK(predictCandidates(back, input.data()) == c);
}
