// The last accepted step ends of an integration, and the interpolant through
// them.
//
// IDAS's interpolant over its last step of order k (what IDAGetDky
// differentiates) is the polynomial through the last k + 1 accepted values
// (t_n, y_n), ..., (t_{n-k}, y_{n-k}): its arrays phi_j are that polynomial's
// modified divided differences (Brenan, Campbell & Petzold, "Numerical
// Solution of Initial-Value Problems in DAEs", ch. 5). Built here from the
// values themselves, its Taylor coefficients about t_n cost k(k+1)/2
// independent divisions per step; the k IDAGetDky calls it replaces each
// recomputed their coefficients through chained divisions.
#pragma once

#include <array>
#include <span>

#include <Eigen/Core>

namespace mechsynth::multibody {

class StepHistory {
 public:
  static constexpr int kMaxOrder = 5;  ///< BDF orders 1..5

  /// Forgets every point; the values to come have n components.
  void reset(int n);
  /// Adds the accepted value y (n components) at time t, after the last one.
  void push(double t, const double* y);
  int size() const { return count_; }

  /// Column j of D (n x kMaxOrder + 1) for the given rows: y^(j)(t_n) / j!
  /// of the polynomial through the newest order + 1 points (1 <= order <
  /// size()), t_n the newest time. Other rows and columns are untouched.
  void taylor(int order, std::span<const int> rows, Eigen::MatrixXd& D) const;

 private:
  static constexpr int kPoints = kMaxOrder + 1;
  Eigen::Matrix<double, Eigen::Dynamic, kPoints> y_;  // (n x points) ring
  std::array<double, kPoints> t_{};
  int newest_ = -1, count_ = 0;
  /// The i-th newest point's column in the ring (i = 0: the newest).
  int slot(int i) const { return (newest_ - i + kPoints) % kPoints; }
};

}  // namespace mechsynth::multibody
