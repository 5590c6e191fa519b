// Several mechanisms on one animated page, moving side by side on one clock:
// the solutions of one target with their cognates, or each method's answer
// to one case beside the truth.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "apps/solutions_svg.hpp"

namespace mechsynth::apps {

/// Each mechanism simulated (at its model's tolerances) and drawn in a panel
/// of its own with `target` (targetJson; null: none) in each; a run that
/// stops early moves up to its stop, which its panel names. The panels share
/// the page's budget of numbers, so the page stays under 1 MB.
std::string mechanismsPage(const std::string& title, const std::vector<DrawnMechanism>& drawn,
                           const nlohmann::json& target);

}  // namespace mechsynth::apps
