// Target and achieved trajectories drawn over each other (equal axes), the
// picture of a synthesis (the paper's figures 9 and 10).
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

namespace mechsynth::apps {

struct Curve {
  std::string label;
  Eigen::MatrixXd points;  ///< rows x (x, y)
};

/// The target as dots (precision points) or a thick grey line (dense), each curve on top.
/// The curves in the plane; `unit` labels the axes (the model's length unit).
std::string trajectoryOverlay(const std::string& title, const Curve& target, bool dense, const std::vector<Curve>& curves,
                              const std::string& unit);

}  // namespace mechsynth::apps
