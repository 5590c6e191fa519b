// The mixture density head (mixture.hpp): its loss against the closed form
// of a Gaussian mixture, its gradient against central differences (20 random
// heads), the components sorted by weight; a network trained on a two-answer
// problem keeps both answers where a regression returns their average; the
// model file keeps the head.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <random>

#include "scratch_folder.hpp"
#include "two_answers.hpp"
#include "mechsynth/surrogate/init.hpp"
#include "mechsynth/surrogate/mixture.hpp"
#include "mechsynth/surrogate/model_file.hpp"
#include "mechsynth/surrogate/trainer.hpp"

using namespace mechsynth::surrogate;

TEST_CASE("mixture loss: the closed form, and its gradient against central differences (20 random heads)") {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    const Mixture m{1 + trial % 4, 1 + trial % 3};
    std::vector<float> out(static_cast<size_t>(m.outputs()));
    for (auto& v : out) v = static_cast<float>(0.5 * n(rng));
    // log sigmas inside the held range, where the loss is the plain mixture's
    for (size_t j = static_cast<size_t>(m.components * (1 + m.parameters)); j < out.size(); ++j)
      out[j] = std::clamp(out[j], static_cast<float>(kLeastLogSigma) + 0.1f, static_cast<float>(kMostLogSigma) - 0.1f);
    std::vector<double> u(static_cast<size_t>(m.parameters)), g(out.size());
    for (auto& v : u) v = 0.5 + 0.3 * n(rng);
    const double loss = mixtureLoss(m, out.data(), u.data(), g.data());
    // -log sum_k pi_k prod_d N(u_d; mu_kd, sigma_kd), directly
    double wsum = 0, p = 0;
    for (int k = 0; k < m.components; ++k) wsum += std::exp(static_cast<double>(out[static_cast<size_t>(k)]));
    for (int k = 0; k < m.components; ++k) {
      double dens = std::exp(static_cast<double>(out[static_cast<size_t>(k)])) / wsum;
      for (int d = 0; d < m.parameters; ++d) {
        const double mu = out[static_cast<size_t>(m.components + k * m.parameters + d)];
        const double s = std::exp(static_cast<double>(out[static_cast<size_t>(m.components + m.components * m.parameters + k * m.parameters + d)]));
        dens *= std::exp(-0.5 * std::pow((u[static_cast<size_t>(d)] - mu) / s, 2)) / (s * std::sqrt(2 * M_PI));
      }
      p += dens;
    }
    CHECK(loss == doctest::Approx(-std::log(p)).epsilon(1e-5));
    // the gradient in the raw outputs: central differences of the loss in double
    std::vector<float> o2 = out;
    for (size_t j = 0; j < out.size(); ++j) {
      const float h = 1e-2f;
      std::vector<double> scratch(out.size());
      o2[j] = out[j] + h;
      const double up = mixtureLoss(m, o2.data(), u.data(), scratch.data());
      o2[j] = out[j] - h;
      const double down = mixtureLoss(m, o2.data(), u.data(), scratch.data());
      o2[j] = out[j];
      const double fd = (up - down) / (2.0 * static_cast<double>(h));
      CHECK(g[j] == doctest::Approx(fd).epsilon(2e-3).scale(1.0));
    }
    const auto comps = mixtureComponents(m, out.data());
    double total = 0;
    for (size_t k = 0; k < comps.size(); ++k) {
      total += comps[k].weight;
      if (k > 0) CHECK(comps[k].weight <= comps[k - 1].weight);
    }
    CHECK(total == doctest::Approx(1.0).epsilon(1e-9));
  }
}

TEST_CASE("mixture network: two answers to one input are kept apart, where a regression averages them") {
  const mechsynth::testing::TwoAnswers problem;
  const std::vector<float>& input = problem.input;
  auto trained = [&](int mixture, uint64_t seed) {
    const int outputs = mixture > 0 ? Mixture{mixture, 1}.outputs() : 1;
    return problem.trained(outputs, [mixture](SurrogateModel& m) { m.mixture = mixture; }, seed);
  };
  for (uint64_t seed : {3, 4, 5}) {
    INFO("seed " << seed);
    CHECK(predict(trained(0, seed), input.data())[0] == doctest::Approx(0.5).epsilon(0.05));
    const auto c = predictCandidates(trained(3, seed), input.data());
    REQUIRE(c.size() == 3);
    // the two most probable components are the two answers
    const double a = std::min(c[0][0], c[1][0]), b = std::max(c[0][0], c[1][0]);
    CHECK(a == doctest::Approx(0.2).epsilon(0.05));
    CHECK(b == doctest::Approx(0.8).epsilon(0.05));
  }
  const SurrogateModel mixture = trained(3, 3);
  const auto c = predictCandidates(mixture, input.data());
  // and the file keeps the head
  const auto dir = mechsynth::testing::scratchFolder("mechsynth_mixture");
  saveModel((dir / "m.msnet").string(), mixture);
  const SurrogateModel back = loadModel((dir / "m.msnet").string());
  CHECK(back.mixture == 3);
  CHECK(predictCandidates(back, input.data()) == c);
}
