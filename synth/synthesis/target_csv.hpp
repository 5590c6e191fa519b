// Target trajectories as CSV: a header naming the columns t (or time), x and
// y (any order and case, other columns ignored), then one point per row. Without a t column
// the target is a path: points in the order the mechanism must pass them,
// at instants the synthesis finds (free timing).
#pragma once

#include <string>
#include <vector>

#include "mechsynth/multibody/model/model.hpp"

namespace mechsynth::synth {

struct TargetPoints {
  std::vector<double> t, x, y;  ///< t empty for a path without timing
  bool timed = true;   ///< false: a path, its instants free
  bool dense = false;  ///< the model's own sample instants (what a surrogate needs)
  std::vector<std::string> ignored;  ///< the header's other columns, in order
  std::string point;  ///< P where the columns are P.x, P.y (a simulate --csv file); empty for x, y
  size_t size() const { return x.size(); }
};

/// The fewest points a target without times may have.
inline constexpr size_t kFewestPathPoints = 3;

/// Errors are multibody::LinkageError "file:line:col: message", among them
/// a time outside `span` when it is given; common::InputError for a file
/// that cannot be read or is over its budget.
TargetPoints readTarget(const std::string& path, const multibody::TimeSpan* span = nullptr);
/// The same from the file's text (`path` names it in messages).
TargetPoints parseTarget(const std::string& text, const std::string& path, const multibody::TimeSpan* span = nullptr);

}  // namespace mechsynth::synth
