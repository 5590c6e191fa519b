#include "mechsynth/multibody/integrator/step_history.hpp"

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

void StepHistory::newton(int order, std::span<const int> rows, Eigen::MatrixXd& D, Nodes& z) const {
  assert(order >= 1 && order <= kMaxOrder && order < count_);
  const int K = order;
  const double tn = t_[static_cast<size_t>(newest_)];
  for (int i = 0; i <= K; ++i) {
    const int at = slot(i);
    z[static_cast<size_t>(i)] = t_[static_cast<size_t>(at)] - tn;
    for (const int r : rows) D(r, i) = y_(r, at);
  }
  // Divided differences in place, order by order; the rows innermost: the
  // operations of one order are all independent.
  for (int j = 1; j <= K; ++j)
    for (int i = K; i >= j; --i) {
      const double w = 1.0 / (z[static_cast<size_t>(i)] - z[static_cast<size_t>(i - j)]);
      for (const int r : rows) D(r, i) = (D(r, i) - D(r, i - 1)) * w;
    }
}

}  // namespace mechsynth::multibody
