// What `mechsynth view` animates: a run as the JSON its page draws from.
#pragma once

#include <span>
#include <string>

#include <nlohmann/json.hpp>

#include "mechsynth/multibody/integrator/simulator.hpp"

namespace mechsynth::apps {

/// The run r of model m at parameters p as the view's scene: bodies (their
/// points in their own frames), body coordinates q and output positions at
/// the samples shown (every sample up to most_samples, else evenly spaced
/// ones; never an interpolated position), joints, springs, gears, forces,
/// the drivers' travel, driver torques, parameters and the run's end.
nlohmann::json viewScene(const multibody::Model& m, std::span<const double> p, const multibody::SimulationResult& r,
                         const std::string& title, Eigen::Index most_samples = 4000);

/// The self-contained HTML page that animates `scene` (no network: its
/// script, style and data inline; a content policy that forbids the rest).
std::string viewPage(const nlohmann::json& scene);

}  // namespace mechsynth::apps
