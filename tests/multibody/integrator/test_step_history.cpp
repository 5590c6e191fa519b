// StepHistory's interpolant (step_history.hpp): through the last order + 1
// step ends it reproduces a polynomial of that degree exactly, value and
// derivative, whatever the step sizes and however often the ring has wrapped.
#include <doctest/doctest.h>

#include <random>

#include "mechsynth/multibody/integrator/step_history.hpp"

using namespace mechsynth::multibody;

TEST_CASE("step history: the interpolant through the last order + 1 points reproduces polynomials of that degree") {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> step(1e-3, 4e-2), coef(-2.0, 2.0);
  for (int order = 1; order <= StepHistory::kMaxOrder; ++order) {
    CAPTURE(order);
    std::vector<double> c(static_cast<size_t>(order + 1));
    for (double& x : c) x = coef(rng);
    auto p = [&](double t) {
      double v = 0.0;
      for (size_t j = c.size(); j-- > 0;) v = v * t + c[j];
      return v;
    };
    auto dp = [&](double t) {
      double v = 0.0;
      for (size_t j = c.size(); j-- > 1;) v = v * t + static_cast<double>(j) * c[j];
      return v;
    };
    StepHistory h;
    h.reset(2);
    double tn = 0.3, first = 0.0;
    for (int i = 0; i < 9; ++i) {  // 9 points: the ring of 6 wraps
      if (i > 0) tn += step(rng);
      if (i == 8 - order) first = tn;  // the oldest node the interpolant uses
      const double y[2] = {p(tn), 100.0 + 50.0 * p(tn)};  // the second as a coordinate in mm
      h.push(tn, y);
    }
    Eigen::MatrixXd D = Eigen::MatrixXd::Constant(2, StepHistory::kMaxOrder + 1, -7.0);
    StepHistory::Nodes z{};
    const int rows[2] = {0, 1};
    h.newton(order, rows, D, z);
    CHECK(z[0] == 0.0);
    CHECK(z[static_cast<size_t>(order)] == doctest::Approx(first - tn).epsilon(1e-12));
    const double span = tn - first;
    for (double u = -1.2; u <= 0.2; u += 0.1) {  // over the nodes and a little beyond
      const double dt = u * span, t = tn + dt;
      CHECK(StepHistory::value(&D(0, 0), 2, z, order, dt) == doctest::Approx(p(t)).epsilon(1e-10));
      CHECK(StepHistory::value(&D(1, 0), 2, z, order, dt) == doctest::Approx(100.0 + 50.0 * p(t)).epsilon(1e-10));
      CHECK(StepHistory::derivative(&D(0, 0), 2, z, order, dt) == doctest::Approx(dp(t)).epsilon(1e-8));
    }
    if (order < StepHistory::kMaxOrder) CHECK(D(0, StepHistory::kMaxOrder) == -7.0);  // untouched beyond the order
  }
}
