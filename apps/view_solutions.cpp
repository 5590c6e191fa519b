#include "apps/view_solutions.hpp"

#include <algorithm>

#include "apps/view_scene.hpp"
#include "mechsynth/multibody/integrator/simulator.hpp"

namespace mechsynth::apps {

std::string mechanismsPage(const std::string& title, const std::vector<DrawnMechanism>& drawn,
                           const nlohmann::json& target) {
  std::vector<nlohmann::json> panels;
  const auto budget = kPageNumbers / static_cast<Eigen::Index>(std::max<size_t>(drawn.size(), 1));
  for (const DrawnMechanism& d : drawn) {
    const multibody::SimulationResult run = multibody::Simulator(*d.model, {}).run(d.parameters);
    nlohmann::json scene = viewScene(*d.model, d.parameters, run, d.label, kPageSamples, budget);
    if (!target.is_null()) scene["target"] = target;
    panels.push_back(std::move(scene));
  }
  return viewPage(title, panels);
}

}  // namespace mechsynth::apps
