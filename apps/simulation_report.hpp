// What `mechsynth simulate` writes: the CSV of a run, its JSON summary and
// the SVG of the mechanism with its traced output points.
#pragma once

#include <span>
#include <string>

#include <nlohmann/json.hpp>

#include "apps/svg.hpp"
#include "mechsynth/multibody/integrator/simulator.hpp"
#include "mechsynth/multibody/model/geometry.hpp"

namespace mechsynth::apps {

/// Columns t; P.x, P.y per output point; B.x, B.y, B.phi per body; and with
/// sensitivities dP.x/dq, dP.y/dq per output and parameter. Full precision,
/// in the model's units (phi in its angle unit).
void writeSimulationCsv(const std::string& path, const multibody::Model& m, const multibody::SimulationResult& r);

/// Model summary, run summary, energy (dynamic), joint forces and driver torques
/// (from the multipliers, or by inverse dynamics for a kinematic model with masses).
nlohmann::json simulationJson(const multibody::Model& m, std::span<const double> p,
                              const multibody::SimulationResult& r);

/// The mechanism's bodies and revolute joints at output row k of r (ground
/// pivots as triangles), in `stroke`, its plates filled with `fill`.
void drawPose(SvgCanvas& c, const multibody::Model& m, const multibody::Geometry& g, const multibody::SimulationResult& r,
              Eigen::Index k, const std::string& stroke, const std::string& fill, const std::string& dash = "");

/// The mechanism at t0 with the traced outputs and `ghosts` lighter intermediate poses.
std::string mechanismSvg(const multibody::Model& m, std::span<const double> p, const multibody::SimulationResult& r,
                         int ghosts);

}  // namespace mechsynth::apps
