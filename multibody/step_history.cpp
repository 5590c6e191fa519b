#include "multibody/step_history.hpp"

#include <cassert>

namespace mechsynth::multibody {

void StepHistory::reset(int n) {
  y_.resize(n, kPoints);
  newest_ = -1;
  count_ = 0;
}

void StepHistory::push(double t, const double* y) {
  newest_ = (newest_ + 1) % kPoints;
  t_[static_cast<size_t>(newest_)] = t;
  y_.col(newest_) = Eigen::Map<const Eigen::VectorXd>(y, y_.rows());
  if (count_ < kPoints) ++count_;
}

void StepHistory::taylor(int order, std::span<const int> rows, Eigen::MatrixXd& D) const {
  assert(order >= 1 && order <= kMaxOrder && order < count_);
  const auto k = static_cast<size_t>(order);
  std::array<int, kPoints> at{};    // ring column of the i-th newest point
  std::array<double, kPoints> z{};  // its time relative to the newest, t_{n-i} - t_n
  const double tn = t_[static_cast<size_t>(newest_)];
  for (size_t i = 0; i <= k; ++i) {
    at[i] = slot(static_cast<int>(i));
    z[i] = t_[static_cast<size_t>(at[i])] - tn;
  }
  // inv[j][i] = 1 / (z_i - z_{i-j}): the divided differences' denominators.
  std::array<std::array<double, kPoints>, kPoints> inv;
  for (size_t j = 1; j <= k; ++j)
    for (size_t i = j; i <= k; ++i) inv[j][i] = 1.0 / (z[i] - z[i - j]);
  for (const int r : rows) {
    // Newton's form p = sum_j d_j prod_{i<j} (dt - z_i), dt = t - t_n, ...
    std::array<double, kPoints> d;
    for (size_t i = 0; i <= k; ++i) d[i] = y_(r, at[i]);
    for (size_t j = 1; j <= k; ++j)
      for (size_t i = k; i >= j; --i) d[i] = (d[i] - d[i - 1]) * inv[j][i];
    // ... expanded in powers of dt, multiplying the factors in from the
    // innermost: c (degree k - 1 - j) times (dt - z_j), plus d_j.
    std::array<double, kPoints> c;
    c[0] = d[k];
    for (size_t j = k; j-- > 0;) {
      const size_t degree = k - 1 - j;
      c[degree + 1] = c[degree];
      for (size_t m = degree; m >= 1; --m) c[m] = c[m - 1] - z[j] * c[m];
      c[0] = d[j] - z[j] * c[0];
    }
    for (size_t j = 0; j <= k; ++j) D(r, static_cast<Eigen::Index>(j)) = c[j];
  }
}

}  // namespace mechsynth::multibody
