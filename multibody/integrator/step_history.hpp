// The last accepted step ends of an integration, and the interpolant through
// them.
//
// IDAS's interpolant over its last step of order k (what IDAGetDky
// differentiates) is the polynomial through the last k + 1 accepted values
// (t_n, y_n), ..., (t_{n-k}, y_{n-k}): its arrays phi_j are that polynomial's
// modified divided differences (Brenan, Campbell & Petzold, "Numerical
// Solution of Initial-Value Problems in DAEs", ch. 5). Here it comes from the
// values themselves in Newton's form,
//   y(t) = d_0 + (t - t_n) (d_1 + (t - t_{n-1}) (d_2 + ... (t - t_{n-k+1}) d_k)),
// evaluated like Horner's scheme: k(k+1)/2 divisions per step, instead of the
// k IDAGetDky calls that each recomputed their coefficients through chained
// divisions (13 % of a run without sensitivities).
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
  /// The newest point (size() > 0): its time and its n values.
  double newestTime() const { return t_[static_cast<size_t>(newest_)]; }
  const double* newest() const { return y_.col(newest_).data(); }

  /// Times of the nodes relative to the newest: z_j = t_{n-j} - t_n.
  using Nodes = std::array<double, kMaxOrder + 1>;
  /// Newton's form of the polynomial through the newest order + 1 points
  /// (1 <= order < size()), for the given rows: column j of D (n x kMaxOrder
  /// + 1) gets d_j, z the nodes. Other rows and columns are untouched.
  void newton(int order, std::span<const int> rows, Eigen::MatrixXd& D, Nodes& z) const;

  /// The interpolant at t = t_n + dt from newton()'s d (stride apart) and z,
  /// and its derivative.
  static double value(const double* d, int stride, const Nodes& z, int order, double dt) {
    double v = d[order * stride];
    for (int j = order - 1; j >= 0; --j) v = v * (dt - z[static_cast<size_t>(j)]) + d[j * stride];
    return v;
  }
  static double derivative(const double* d, int stride, const Nodes& z, int order, double dt) {
    double v = d[order * stride], dv = 0.0;
    for (int j = order - 1; j >= 0; --j) {
      const double f = dt - z[static_cast<size_t>(j)];
      dv = dv * f + v;
      v = v * f + d[j * stride];
    }
    return dv;
  }

 private:
  static constexpr int kPoints = kMaxOrder + 1;
  Eigen::Matrix<double, Eigen::Dynamic, kPoints> y_;  // (n x points) ring
  std::array<double, kPoints> t_{};
  int newest_ = -1, count_ = 0;
  /// The i-th newest point's column in the ring (i = 0: the newest).
  int slot(int i) const { return (newest_ - i + kPoints) % kPoints; }
};

}  // namespace mechsynth::multibody
