// Which of several designs are different mechanisms: those whose fixed
// pivots (the ground's points of its revolute joints) lie apart. A path's
// exact solutions are isolated, so two that share their pivots are one
// mechanism (the same linkage, perhaps driven from its other pivot); a
// Roberts cognate moves one pivot to the curve's third focus. Pivots are
// compared as sets: a cognate file lists its joints in its own order.
#pragma once

#include <span>
#include <vector>

#include <Eigen/Core>

#include "mechsynth/multibody/model/model.hpp"

namespace mechsynth::synth {

/// The model's fixed pivots at parameters p, in joint order.
std::vector<Eigen::Vector2d> fixedPivots(const multibody::Model& m, std::span<const double> p);

/// Whether two pivot sets are one mechanism's: as many pivots, each of
/// either within `tol` of one of the other's [length].
bool samePivots(const std::vector<Eigen::Vector2d>& a, const std::vector<Eigen::Vector2d>& b, double tol);

/// The distinct mechanisms among pivot sets, first come first kept: the
/// indices of the kept ones.
std::vector<size_t> distinctPivotSets(const std::vector<std::vector<Eigen::Vector2d>>& sets, double tol);

/// The designs (parameter sets) that are distinct mechanisms, first come first kept.
std::vector<std::vector<double>> distinctDesigns(const multibody::Model& m, const std::vector<std::vector<double>>& parameters,
                                                 double tol);

/// How many distinct mechanisms a path's exact solutions are, by the
/// search alone and with every solution's two Roberts cognates added
/// (a four-bar's; a model without cognates counts its solutions only).
struct ExactSolutions {
  int found = 0;
  int with_cognates = 0;
};
ExactSolutions countExactSolutions(const multibody::Model& m, const std::vector<std::vector<double>>& parameters,
                                   double tol);

}  // namespace mechsynth::synth
