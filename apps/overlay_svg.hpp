// Target and achieved trajectories drawn over each other (equal axes), the
// picture of a synthesis (the paper's figures 9 and 10), and for a timed fit
// each coordinate against time as well.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

namespace mechsynth::apps {

struct Curve {
  std::string label;
  Eigen::MatrixXd points;  ///< rows x (x, y)
  int series = -1;         ///< its method's index, for one colour per method across pictures (-1: its place)
  std::vector<double> t;   ///< the rows' instants [s] where timed (timedOverlay)
};

/// The target as dots (precision points) or a thick grey line (dense), each
/// curve on top in its series' colour and dash, the legend beside them.
/// The curves in the plane; `unit` labels the axes (the model's length unit).
std::string trajectoryOverlay(const std::string& title, const Curve& target, bool dense, const std::vector<Curve>& curves,
                              const std::string& unit);

/// A timed fit: the plane picture above, and under it x and y against time,
/// the target's at its instants (Curve::t) and each curve's at its own.
std::string timedOverlay(const std::string& title, const Curve& target, bool dense, const std::vector<Curve>& curves,
                         const std::string& unit);

}  // namespace mechsynth::apps
