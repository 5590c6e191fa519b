// The search on a path without timing: rounds that screen many drawn
// designs by how well their curve, placed as the model allows, passes
// through the points in order (one simulation each), then descend with LM
// from the best few, each placed first and given the instants where its
// curve passes nearest the points.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mechsynth/synth/synthesis/minima.hpp"
#include "mechsynth/synth/synthesis/path_alignment.hpp"
#include "mechsynth/synth/synthesis/solver_options.hpp"
#include "mechsynth/synth/synthesis/synthesis_stop.hpp"
#include "mechsynth/synth/synthesis/trajectory_objective.hpp"

namespace mechsynth::synth {

/// Draws a design's parameters (the design variables but the instants) into x.
using DrawDesign = std::function<void(std::mt19937_64& rng, std::vector<double>& x)>;

/// One round of a path's search.
struct SearchRound {
  std::string name;   ///< for the stop text: "round 2"
  uint64_t seed = 1;  ///< of the draws
  int screened = 0;   ///< designs that meet the requirements and complete the cycle, drawn and ranked
  int descents = 0;   ///< LM descents from the best of them
  bool blind = true;  ///< the draws ignore the target (Minima::add)
};

/// The best design a search has found so far (empty: none).
struct BestDesign {
  std::vector<double> x;
  double objective = 0;
  void offer(const std::vector<double>& y, double v) {
    if (x.empty() || v < objective) x = y, objective = v;
  }
};

/// Design x (the parameters' part) moved by T as the model's placement
/// allows (x itself without one), its curve given, with the instants where
/// the moved curve passes nearest the points; nothing if placed outside the box.
std::optional<std::vector<double>> placedStart(const TrajectoryObjective& f, std::vector<double> x,
                                               const Eigen::MatrixXd& curve, const Similarity& T);
/// Whether a path's search holds what it was asked for: as many distinct
/// designs at the target (within 10x the stopping RMSE) as o.solutions.
bool enoughExact(const SolverOptions& o, const Minima& seen);
/// One round: designs drawn by `draw`, screened, then the descents; keeps the
/// best in `best`, every end in `seen`; true once the search may stop
/// (enoughExact, or the agreement rule at the round's end).
bool screenAndDescend(const TrajectoryObjective& f, const SolverOptions& o, const DrawDesign& draw,
                      const SearchRound& round, BestDesign& best, StageStop& termination, Minima& seen);
/// A path's global search: rounds (o.global_restarts + 1, other seeds) over
/// uniform draws in the box, 40 screened designs per descent.
std::vector<double> pathSearch(const TrajectoryObjective& f, const SolverOptions& o, StageStop& termination,
                               Minima& seen);

}  // namespace mechsynth::synth
