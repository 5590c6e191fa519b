#include "mechsynth/synth/synthesis/placement.hpp"

#include <cmath>
#include <limits>
#include <numbers>

#include "mechsynth/multibody/integrator/simulator.hpp"

namespace mechsynth::synth {

namespace {

double sizeOf(const Eigen::MatrixXd& c) {
  return (c.colwise().maxCoeff() - c.colwise().minCoeff()).norm();
}

// Whether the points of `c` (S x 2) all lie within tol of their mean.
bool constant(const Eigen::MatrixXd& c, double tol) {
  const Eigen::RowVector2d m = c.colwise().mean();
  return (c.rowwise() - m).rowwise().norm().maxCoeff() <= tol;
}

}  // namespace

Placement detectPlacement(const multibody::Model& model, const std::vector<int>& index, std::span<const double> params,
                          const CurveOf& curve_of, std::span<const double> x) {
  Placement pl;
  multibody::SimulatorOptions o = multibody::SimulatorOptions::outputsOnly();
  o.rtol = 1e-9;
  o.sensitivities = true;
  for (int k : index) o.sens_parameters.push_back(model.parameters()[static_cast<size_t>(k)].name);
  multibody::Simulator sim(model, o);
  const multibody::SimulationResult r = sim.run(params);
  if (!r.summary.ok() || r.points.rows() < 3) return pl;
  const Eigen::MatrixXd C = r.points.leftCols(2);
  const double L = std::max(sizeOf(C), 1e-300), tol = 1e-5 * L;
  const Eigen::Index S = C.rows();
  auto along = [&](size_t j, const Eigen::RowVector2d& e) {
    return (r.dpoints[j].leftCols(2).rowwise() - e).rowwise().norm().maxCoeff() <= 1e-5;
  };
  for (size_t j = 0; j < index.size(); ++j) {
    if (pl.shift_x < 0 && along(j, {1.0, 0.0})) pl.shift_x = static_cast<int>(j);
    else if (pl.shift_y < 0 && along(j, {0.0, 1.0})) pl.shift_y = static_cast<int>(j);
  }
  if (pl.shift_x < 0 || pl.shift_y < 0) return {};
  for (size_t j = 0; j < index.size() && pl.angle < 0; ++j) {
    if (static_cast<int>(j) == pl.shift_x || static_cast<int>(j) == pl.shift_y) continue;
    // dC/dp = J (C - c): the centre c = C + J dC/dp is the same at every instant
    Eigen::MatrixXd c = C;
    c.col(0) -= r.dpoints[j].col(1), c.col(1) += r.dpoints[j].col(0);
    if (r.dpoints[j].leftCols(2).rowwise().norm().maxCoeff() > 1e-3 * L && constant(c, tol)) pl.angle = static_cast<int>(j);
  }
  // the rest together: sum_j x_j dC/dx_j = C - c, the same centre c throughout
  Eigen::MatrixXd grow = Eigen::MatrixXd::Zero(S, 2);
  std::vector<int> rest;
  for (size_t j = 0; j < index.size(); ++j) {
    const int J = static_cast<int>(j);
    if (J == pl.shift_x || J == pl.shift_y || J == pl.angle) continue;
    rest.push_back(J);
    grow += x[j] * r.dpoints[j].leftCols(2);
  }
  if (!rest.empty() && grow.rowwise().norm().maxCoeff() > 1e-3 * L && constant(C - grow, tol)) pl.scaled = rest;
  // the check: a finite move of this design, with what the detection found, then less
  const std::vector<double> open_lo(x.size(), -std::numeric_limits<double>::infinity()),
      open_hi(x.size(), std::numeric_limits<double>::infinity());
  for (int attempt = 0; attempt < 3; ++attempt) {
    const PlacementFreedom f = pl.freedom();
    const Similarity T{f.scale ? 1.15 : 1.0, f.rotate ? 0.7 : 0.0, Eigen::Vector2d(0.05 * L, -0.03 * L)};
    Eigen::MatrixXd moved;
    if (const auto y = place(pl, x, C, T, curve_of, open_lo, open_hi); y && curve_of(*y, moved) && moved.rows() == S) {
      double worst = 0.0;
      for (Eigen::Index s = 0; s < S; ++s) worst = std::max(worst, (moved.row(s).transpose() - T(C.row(s).transpose())).norm());
      if (worst <= 1e-6 * L) return pl;
    }
    if (!pl.scaled.empty()) pl.scaled.clear();
    else if (pl.angle >= 0) pl.angle = -1;
    else return {};
  }
  return {};
}

PlacementFreedom Placement::freedomAt(std::span<const double> x, std::span<const double> lower,
                                       std::span<const double> upper) const {
  PlacementFreedom f = freedom();
  for (int j : scaled) {
    const auto J = static_cast<size_t>(j);
    if (x[J] > 0.0) f.max_scale = std::min(f.max_scale, upper[J] / x[J]), f.min_scale = std::max(f.min_scale, lower[J] / x[J]);
    if (x[J] < 0.0) f.max_scale = std::min(f.max_scale, lower[J] / x[J]), f.min_scale = std::max(f.min_scale, upper[J] / x[J]);
  }
  return f;
}

std::optional<std::vector<double>> place(const Placement& pl, std::span<const double> x, const Eigen::MatrixXd& curve,
                                         const Similarity& T, const CurveOf& curve_of, std::span<const double> lower,
                                         std::span<const double> upper) {
  const PlacementFreedom f = pl.freedom();
  if (!f.shift) return std::nullopt;
  std::vector<double> y(x.begin(), x.end());
  auto inside = [&](int j) { return y[static_cast<size_t>(j)] >= lower[static_cast<size_t>(j)] && y[static_cast<size_t>(j)] <= upper[static_cast<size_t>(j)]; };
  bool moved = false;
  if (f.rotate && T.angle != 0.0) {
    double& a = y[static_cast<size_t>(pl.angle)];
    a += T.angle;
    const double turn = 2.0 * std::numbers::pi;
    const double lo = lower[static_cast<size_t>(pl.angle)], hi = upper[static_cast<size_t>(pl.angle)];
    if (std::isfinite(lo) && a < lo) a += turn * std::ceil((lo - a) / turn);
    if (std::isfinite(hi) && a > hi) a -= turn * std::ceil((a - hi) / turn);
    if (!inside(pl.angle)) return std::nullopt;
    moved = true;
  } else if (T.angle != 0.0) {
    return std::nullopt;
  }
  if (f.scale && T.scale != 1.0) {
    for (int j : pl.scaled) {
      y[static_cast<size_t>(j)] *= T.scale;
      if (!inside(j)) return std::nullopt;
    }
    moved = true;
  } else if (T.scale != 1.0) {
    return std::nullopt;
  }
  Eigen::MatrixXd now = curve;
  if (moved && (!curve_of(y, now) || now.rows() != curve.rows())) return std::nullopt;
  const Eigen::Index S = curve.rows();
  Eigen::MatrixXd gap(S, 2);
  for (Eigen::Index s = 0; s < S; ++s) gap.row(s) = (T(curve.row(s).transpose()) - now.row(s).transpose()).transpose();
  if (!constant(gap, 1e-7 * std::max(sizeOf(now), 1e-300))) return std::nullopt;
  const Eigen::RowVector2d shift = gap.colwise().mean();
  y[static_cast<size_t>(pl.shift_x)] += shift.x();
  y[static_cast<size_t>(pl.shift_y)] += shift.y();
  if (!inside(pl.shift_x) || !inside(pl.shift_y)) return std::nullopt;
  return y;
}

}  // namespace mechsynth::synth
