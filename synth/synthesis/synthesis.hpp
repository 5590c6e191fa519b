// Trajectory synthesis in three parts: the options (solver_options.hpp),
// the solve (synthesise, over the objective of trajectory_objective.hpp) and
// its summary (SynthesisResult). It finds the design parameters of a linkage
// whose first output point follows a target (a dense trajectory or a few
// precision points at given times, or a path without timing).
//
// Methods: the trained network alone; a local gradient method; a
// derivative-free local method; a global method followed by the local one;
// and the hybrid: the network's estimate refined by a local method, by
// default mechsynth's Levenberg-Marquardt on the residuals
// (levenberg_marquardt.hpp), and by the global method if that does not
// converge (the objective is a least-squares sum and IDAS gives its exact
// Jacobian: from the network's estimate it converges in about ten
// simulations, where NLopt's SLSQP needs forty). NLopt sees the design
// scaled to the unit box.
#pragma once

#include <string>
#include <vector>

#include "mechsynth/surrogate/model_file.hpp"
#include "mechsynth/synth/synthesis/solver_options.hpp"
#include "mechsynth/synth/synthesis/synthesis_stop.hpp"
#include "mechsynth/synth/synthesis/trajectory_objective.hpp"

namespace mechsynth::synth {

/// One of the distinct designs a search found (SolverOptions::solutions).
struct Solution {
  std::vector<double> design, parameters;
  double rmse = 0;               ///< over the target points [length]
  std::vector<double> instants;  ///< a path's
  int descents = 1;              ///< descents that ended at it
  bool singular = false;         ///< its motion stops before the last point (rmse: over the points it reaches)
};

struct SynthesisResult {
  std::string method, algorithm, termination;
  SynthesisStop stop = SynthesisStop::Failed;
  std::vector<double> design;      ///< the design variables
  std::vector<double> parameters;  ///< every parameter of the model
  double objective = 0;  ///< mean squared error, a point not reached at the penalty [length^2]
  double score = 0;      ///< sqrt(objective): what comparisons rank [length]
  double rmse = 0;       ///< over the target points the design reaches [length]
  double sse = 0;        ///< the sum of squared distances over them [length^2] (the literature's tracking error)
  std::vector<double> instants;  ///< a path without timing: each point's instant within the cycle [s]
  double order_excess = 0;       ///< a path: how far its points spread beyond one cycle [s] (0: in order)
  bool singular = false;  ///< the design cannot complete the motion
  long points = 0;        ///< target points
  long reached = 0;       ///< target points reached (all unless singular)
  std::string length_unit;  ///< the model's, for the RMSE
  std::string singular_cause;  ///< the run's cause and time, when singular
  long simulator_calls = 0;
  double wall_s = 0;
  /// A path's surrogate and hybrid: the candidate designs of the network or
  /// index, and how many of them complete the cycle (the others are dropped).
  int candidates = 0, candidates_complete = 0;
  std::vector<Solution> solutions;  ///< the best distinct designs found, best first (the result among them)
  /// One line for people: method, RMSE, stop and cost.
  std::string briefReport() const;
};

enum class Method { Surrogate, Local, DerivativeFree, Global, Hybrid };
Method parseMethod(const std::string& name);  ///< throws std::invalid_argument listing the names
std::string methodName(Method m);

struct PathIndex;
class TrajectoryIndex;

/// Runs `method`; the surrogate and hybrid methods need an inverse: for a
/// dense timed target a trajectory network or a trajectory index
/// (trajectory_index.hpp, its o.candidates nearest sets), for a path without
/// timing a path network (path_network.hpp), a path index (path_index.hpp)
/// or both.
SynthesisResult synthesise(const TrajectoryObjective& f, Method method, const SolverOptions& o,
                           const surrogate::SurrogateModel* network = nullptr, const PathIndex* index = nullptr,
                           const TrajectoryIndex* nearest = nullptr);

}  // namespace mechsynth::synth
