// A path's several answers in one picture: each mechanism at its cycle's
// start with the whole curve it traces, through the target's points; a
// solution's cognates in its colour, dashed. The picture of "every
// solution, not their average".
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "mechsynth/multibody/model/model.hpp"
#include "mechsynth/synth/synthesis/cognates.hpp"

namespace mechsynth::apps {

struct DrawnMechanism {
  std::string label;
  const multibody::Model* model = nullptr;  ///< a solution's model, or one of its cognates'
  std::vector<double> parameters;
  int colour = 0;       ///< the solution it belongs to
  bool dashed = false;  ///< a cognate
};

/// Each design of `model` under its label, followed by its cognates ("its
/// left cognate", dashed, in its colour) where it has them; `kept` holds the
/// cognates' models the list points to.
std::vector<DrawnMechanism> designsWithCognates(const multibody::Model& model, const std::vector<std::vector<double>>& designs,
                                                const std::vector<std::string>& labels,
                                                std::vector<std::vector<synth::Cognate>>& kept);

/// Target points (rows x, y) and the mechanisms, simulated over their span.
std::string solutionsSvg(const std::string& title, const Eigen::MatrixXd& target, const std::vector<DrawnMechanism>& drawn);

}  // namespace mechsynth::apps
