// What `mechsynth view` animates: a run as the JSON its page draws from.
#pragma once

#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mechsynth/multibody/integrator/simulator.hpp"

namespace mechsynth::apps {

/// A page's samples and numbers of motion by default: 150,000 numbers keep it under 1 MB.
inline constexpr Eigen::Index kPageSamples = 4000, kPageNumbers = 150000;
/// The most a page holds when more samples are asked for: about 5 MB.
inline constexpr Eigen::Index kLargestPageNumbers = 600000;

/// The run r of model m at parameters p as the view's scene: bodies (their
/// points in their own frames), body coordinates q and output positions at
/// the samples shown (every sample up to most_samples, else evenly spaced
/// ones; never an interpolated position), joints, springs, gears, forces,
/// the drivers' travel, driver torques, a dynamic run's energies,
/// parameters and the run's end. The motion holds at most about
/// `most_numbers` numbers (a page's panels share one budget).
nlohmann::json viewScene(const multibody::Model& m, std::span<const double> p, const multibody::SimulationResult& r,
                         const std::string& title, Eigen::Index most_samples = kPageSamples, Eigen::Index most_numbers = kPageNumbers);

/// A target as a scene's "target": its points, with their instants when timed (t empty for a path).
nlohmann::json targetJson(std::span<const double> t, std::span<const double> x, std::span<const double> y);

/// The self-contained HTML page that animates the panels (viewScenes) side
/// by side on one clock (no network: its script, style and data inline; a
/// content policy that forbids the rest).
std::string viewPage(const std::string& title, const std::vector<nlohmann::json>& panels);

}  // namespace mechsynth::apps
