// The placement a model's design variables allow: variables that shift the
// whole motion of the output point along x or y, one that rotates it about
// a point, and a set that scales it together (the lengths). The nine-variable
// four-bar has all four (x0, y0; th0; r1..r4, rcx, rcy); with its six
// lengths alone as the variables (case A) nothing moves the whole path. Found
// from the sensitivities of the curve at one design (a shift's are (1, 0) at
// every instant, a rotation's J (C - c), a scaling's C - c for a fixed
// centre c), then checked by a finite move of that design; a freedom that
// fails the check is not used. Any model, not only the four-bar.
#pragma once

#include <functional>
#include <optional>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "mechsynth/multibody/model/model.hpp"
#include "mechsynth/synth/synthesis/path_alignment.hpp"

namespace mechsynth::synth {

/// Simulates the output point over the model's samples at design variables
/// x (the parameters' part) -> curve (S x 2); false if the design cannot
/// complete the cycle.
using CurveOf = std::function<bool(std::span<const double> x, Eigen::MatrixXd& curve)>;

struct Placement {
  int shift_x = -1, shift_y = -1;  ///< design variables moving the motion along x, y (-1: none)
  int angle = -1;                  ///< a design variable rotating it [rad] (-1: none)
  std::vector<int> scaled;         ///< design variables scaled together (empty: no scale)
  PlacementFreedom freedom() const {
    return {shift_x >= 0 && shift_y >= 0, shift_x >= 0 && shift_y >= 0 && angle >= 0,
            shift_x >= 0 && shift_y >= 0 && !scaled.empty()};
  }
  /// The same with the scales that keep the scaled variables of x within their bounds.
  PlacementFreedom freedomAt(std::span<const double> x, std::span<const double> lower,
                             std::span<const double> upper) const;
};

/// The placement of the design variables `index` (model parameter indices)
/// of `model`, found at design x (params: every parameter) and checked there
/// by moving it through a finite similarity with `place`.
Placement detectPlacement(const multibody::Model& model, const std::vector<int>& index, std::span<const double> params,
                          const CurveOf& curve_of, std::span<const double> x);

/// The design variables whose motion is T of x's (x's curve given): the
/// angle and scale applied first, then the shift read off the simulated
/// result. Nothing if a variable would leave [lower, upper] (an angle may
/// move by whole turns), the moved design cannot complete the cycle, or its
/// curve is not T of x's within 1e-7 of the curve's size.
std::optional<std::vector<double>> place(const Placement& pl, std::span<const double> x, const Eigen::MatrixXd& curve,
                                         const Similarity& T, const CurveOf& curve_of, std::span<const double> lower,
                                         std::span<const double> upper);

}  // namespace mechsynth::synth
