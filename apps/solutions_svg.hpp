// A path's several answers in one picture: each mechanism at its cycle's
// start with the whole curve it traces, through the target's points; a
// solution's cognates in its colour, dashed. The picture of "every
// solution, not their average".
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "mechsynth/multibody/model/model.hpp"

namespace mechsynth::apps {

struct DrawnMechanism {
  std::string label;
  const multibody::Model* model = nullptr;  ///< a solution's model, or one of its cognates'
  std::vector<double> parameters;
  int colour = 0;       ///< the solution it belongs to
  bool dashed = false;  ///< a cognate
};

/// Target points (rows x, y) and the mechanisms, simulated over their span.
std::string solutionsSvg(const std::string& title, const Eigen::MatrixXd& target, const std::vector<DrawnMechanism>& drawn);

}  // namespace mechsynth::apps
