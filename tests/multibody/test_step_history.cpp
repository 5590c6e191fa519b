// StepHistory's interpolant (step_history.hpp): through the last order + 1
// step ends it reproduces a polynomial of that degree exactly -- its Taylor
// coefficients about the newest point -- whatever the step sizes and however
// often the ring has wrapped.
#include <doctest/doctest.h>

#include <random>

#include "multibody/step_history.hpp"

using namespace mechsynth::multibody;

namespace {

// Coefficients of p(tn + x) in powers of x, for p given in powers of t
// (repeated synthetic division by t - tn).
std::vector<double> shifted(std::vector<double> c, double tn) {
  const size_t n = c.size();
  for (size_t k = 0; k + 1 < n; ++k)
    for (size_t j = n - 1; j > k; --j) c[j - 1] += tn * c[j];
  return c;
}

}  // namespace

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
    StepHistory h;
    h.reset(2);
    double tn = 0.3;
    for (int i = 0; i < 9; ++i) {  // 9 points: the ring of 6 wraps
      if (i > 0) tn += step(rng);
      const double y[2] = {p(tn), 100.0 + 50.0 * p(tn)};  // the second as a coordinate in mm
      h.push(tn, y);
    }
    Eigen::MatrixXd D = Eigen::MatrixXd::Constant(2, StepHistory::kMaxOrder + 1, -7.0);
    const int rows[2] = {0, 1};
    h.taylor(order, rows, D);
    const std::vector<double> want = shifted(c, tn);
    for (int j = 0; j <= order; ++j) {
      const double w = want[static_cast<size_t>(j)];
      CHECK(D(0, j) == doctest::Approx(w).epsilon(1e-8));
      CHECK(D(1, j) == doctest::Approx(j == 0 ? 100.0 + 50.0 * w : 50.0 * w).epsilon(1e-8));
    }
    CHECK(D(0, StepHistory::kMaxOrder) == (order == StepHistory::kMaxOrder ? D(0, order) : -7.0));  // untouched beyond the order
  }
}
