// What a synthesis may change: the design variables (parameters of the
// model, with bounds) and what a designer asks of a four-bar beside the fit.
#pragma once

#include <optional>
#include <span>
#include <vector>

#include "mechsynth/multibody/model/model.hpp"

namespace mechsynth::synth {

/// The design variables: parameters of the model by index, with bounds; the
/// others stay at `base`. A path without timing appends its instants' variables
/// (free_timing.hpp) to lower and upper, after the parameters.
struct DesignSpace {
  std::vector<int> index;
  std::vector<double> lower, upper;
  size_t size() const { return lower.size(); }  ///< every variable, the instants' too
  std::vector<double> base;  ///< every parameter of the model
  /// Every parameter with its range from the model file.
  static DesignSpace all(const multibody::Model& m);
  std::vector<double> full(std::span<const double> x) const;
  std::vector<double> centre() const;
};

/// What a designer asks of a four-bar beside the fit, imposed in the search
/// as residuals that vanish where they hold (synth --require).
struct DesignRequirements {
  bool grashof_crank = false;           ///< s + l <= p + q with the crank the shortest link
  std::optional<double> grashof_margin; ///< p + q - s - l >= this share of the longest link l
  std::optional<double> min_transmission_deg;  ///< the transmission angle over the crank's travel, folded into [0, 90]
  bool any() const { return grashof_crank || grashof_margin || min_transmission_deg; }
};

}  // namespace mechsynth::synth
