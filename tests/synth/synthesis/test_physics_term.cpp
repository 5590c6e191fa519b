// The physics term through the simulator: its gradient with respect to the
// network's weights against central differences of the whole chain
// (network -> parameters -> IDAS -> loss); invalid predictions are reported.
#include <doctest/doctest.h>

#include <cmath>
#include <limits>

#include <random>

#include "mechsynth/surrogate/init.hpp"
#include "mechsynth/synth/reference/paper_case.hpp"
#include "mechsynth/synth/synthesis/simulator_physics.hpp"

using namespace mechsynth;
using surrogate::Seq;

TEST_CASE("physics-term gradient w.r.t. the network weights agrees with central differences through IDAS") {
  const multibody::Model model = synth::paperFourBar();
  multibody::SimulatorOptions so;
  so.rtol = 1e-11;
  const synth::SimulatorPhysics physics(model, so);
  const std::vector<double> lower(synth::kPaperLower.begin(), synth::kPaperLower.end());
  const std::vector<double> upper(synth::kPaperUpper.begin(), synth::kPaperUpper.end());
  // target: the trajectory of one valid set; the network predicts near another
  std::mt19937_64 rng(21);
  const auto sets = synth::sampleValidPaperSets(rng, 2);
  multibody::Simulator sim(model, so);
  const auto tr = sim.run(sets[0]);
  std::vector<float> target;
  for (Eigen::Index k = 0; k < tr.points.rows(); ++k)
    target.push_back(static_cast<float>(tr.points(k, 0))), target.push_back(static_cast<float>(tr.points(k, 1)));

  surrogate::PaperNetworkOptions o;
  o.filters = 3, o.gru1 = 4, o.gru2 = 3;
  surrogate::Sequential<double> net = surrogate::paperNetwork<double>(o);
  surrogate::initialisePaperNetwork(net, o, 5);
  auto w = net.weights();
  *w[9] *= 0.01;  // small output weights, and a bias at the second valid set:
  for (int j = 0; j < 6; ++j) (*w[10])(0, j) = (sets[1][static_cast<size_t>(j)] - lower[static_cast<size_t>(j)]) /
                                            (upper[static_cast<size_t>(j)] - lower[static_cast<size_t>(j)]);
  Seq<double> x(500, 2);
  for (Eigen::Index k = 0; k < 500; ++k) x(k, 0) = (target[2 * static_cast<size_t>(k)] - 170) / 50, x(k, 1) = (target[2 * static_cast<size_t>(k) + 1] - 120) / 50;

  auto lossOf = [&](Seq<double>* gradOut) {
    surrogate::Trace<double> t;
    net.forward(x, t);
    std::vector<double> u(t.output.data(), t.output.data() + 6);
    double L = 0.0;
    Eigen::VectorXd gu;
    std::string why;
    REQUIRE_MESSAGE(surrogate::physicsLoss(physics, u, lower, upper, target, 10.0, L, gu, &why), why);
    if (gradOut) {
      auto grads = net.zeroGradients();
      Seq<double> dout(1, 6);
      for (int j = 0; j < 6; ++j) dout(0, j) = gu(j);
      net.backward(t, dout, grads);
      // flatten in weights() order
      size_t k = 0;
      for (auto& layer : grads)
        for (auto& g : layer) gradOut[k++] = g;
    }
    return L;
  };
  std::vector<Seq<double>> analytic(w.size());
  const double L0 = lossOf(analytic.data());
  CHECK(L0 > 0.0);
  double worst = 0.0, scale = 0.0;
  for (size_t a = 0; a < w.size(); ++a) {
    for (Eigen::Index k = 0; k < w[a]->size(); k += 7) {
      const double keep = w[a]->data()[k], h = 1e-6;
      w[a]->data()[k] = keep + h;
      const double lp = lossOf(nullptr);
      w[a]->data()[k] = keep - h;
      const double lm = lossOf(nullptr);
      w[a]->data()[k] = keep;
      const double fd = (lp - lm) / (2 * h);
      worst = std::max(worst, std::abs(fd - analytic[a].data()[k]));
      scale = std::max(scale, std::abs(fd));
    }
  }
  MESSAGE("physics loss " << L0 << "; max |analytic - central difference| = " << worst << " of " << scale);
  CHECK(worst / scale < 1e-5);
}

TEST_CASE("a singular predicted set is reported invalid with its cause, not NaN") {
  const multibody::Model model = synth::paperFourBar();
  const synth::SimulatorPhysics physics(model);
  const std::vector<double> lower(synth::kPaperLower.begin(), synth::kPaperLower.end());
  const std::vector<double> upper(synth::kPaperUpper.begin(), synth::kPaperUpper.end());
  const std::vector<double> centre(6, 0.5);  // the centre of the box locks up
  std::vector<float> target(1000, 0.0f);
  double L = -1;
  Eigen::VectorXd g;
  std::string why;
  CHECK(!surrogate::physicsLoss(physics, centre, lower, upper, target, 10.0, L, g, &why));
  CHECK(why.find("singular") != std::string::npos);
  CHECK(L == -1);
  // a NaN prediction (a diverged network) is invalid too, named, never a NaN loss
  for (const double bad : {std::nan(""), std::numeric_limits<double>::infinity()}) {
    std::vector<double> u(6, 0.3);
    u[2] = bad;
    why.clear();
    CHECK(!surrogate::physicsLoss(physics, u, lower, upper, target, 10.0, L, g, &why));
    CHECK(why.find("xB") != std::string::npos);
    CHECK(L == -1);
  }
}

TEST_CASE("the training tolerance (rtol 1e-6) keeps the physics term within 1e-3 mm and 1e-3 of max|J|") {
  // the trainer's default: the loss needs far less than the engine's 1e-9,
  // and the looser tolerance halves the cost of each physics evaluation
  const multibody::Model model = synth::paperFourBar();
  multibody::SimulatorOptions loose, tight;
  loose.rtol = 1e-6;
  tight.rtol = 1e-11;
  const synth::SimulatorPhysics fast(model, loose), exact(model, tight);
  std::mt19937_64 rng(77);
  double traj = 0, jac = 0;
  for (const auto& p : synth::sampleValidPaperSets(rng, 40)) {
    const auto a = fast.evaluate(p), b = exact.evaluate(p);
    REQUIRE(a.valid);
    REQUIRE(b.valid);
    traj = std::max(traj, (a.trajectory - b.trajectory).cwiseAbs().maxCoeff());
    jac = std::max(jac, (a.jacobian - b.jacobian).cwiseAbs().maxCoeff() / b.jacobian.cwiseAbs().maxCoeff());
  }
  MESSAGE("physics term at 1e-6 vs 1e-11: trajectory ", traj, " mm, Jacobian ", jac, " of max|J|");
  CHECK(traj < 1e-3);
  CHECK(jac < 1e-3);
}
