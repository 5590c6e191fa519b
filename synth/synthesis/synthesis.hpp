// Trajectory synthesis: find the design parameters of a linkage whose first
// output point follows a target (a dense trajectory or a few precision
// points at given times). The objective is the mean squared distance
// between target and simulated points [length^2], scored by the real
// simulator; its gradient comes from the IDAS sensitivities. A design the
// engine cannot complete (a dead centre on the way) is scored by the points
// it reached plus a fixed penalty per point it did not reach: finite, never
// NaN, and worse than any completed design near the target.
//
// Solvers (NLopt unless said): the trained network alone; a local gradient
// method; a derivative-free local method; a global method followed by the
// local one; and the hybrid: the network's estimate refined by a local
// method, by default mechsynth's Levenberg-Marquardt on the residuals, and
// by the global method if that does not converge (the
// objective is a least-squares sum and IDAS gives its exact Jacobian: from
// the network's estimate it converges in about ten simulations, where
// NLopt's SLSQP needs forty). NLopt sees the design scaled to the unit box.
#pragma once

#include <array>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "multibody/integrator/simulator.hpp"
#include "surrogate/model_file.hpp"
#include "synth/synthesis/free_timing.hpp"
#include "synth/synthesis/path_defects.hpp"
#include "synth/synthesis/placement.hpp"
#include "synth/synthesis/target_csv.hpp"

namespace mechsynth::synth {

/// The design variables: parameters of the model by index, with bounds; the
/// others stay at `base`. A path without timing appends its instants' variables
/// (free_timing.hpp) to lower and upper, after the parameters.
struct DesignSpace {
  std::vector<int> index;
  std::vector<double> lower, upper;
  size_t size() const { return lower.size(); }  ///< every variable, the instants' too
  std::vector<double> base;  ///< every parameter of the model
  /// Every parameter with its range from the model file.
  static DesignSpace all(const multibody::Model& m);
  std::vector<double> full(std::span<const double> x) const;
  std::vector<double> centre() const;
};

/// What a designer asks of a four-bar beside the fit, imposed in the search
/// as residuals that vanish where they hold (synth --require).
struct DesignRequirements {
  bool grashof_crank = false;           ///< s + l <= p + q with the crank the shortest link
  std::optional<double> grashof_margin; ///< p + q - s - l >= this share of the longest link l
  std::optional<double> min_transmission_deg;  ///< the transmission angle over the crank's travel, folded into [0, 90]
  bool any() const { return grashof_crank || grashof_margin || min_transmission_deg; }
};

class TrajectoryObjective {
 public:
  /// tol: IDAS rtol (atol: rtol times the model's size) of the scoring simulations; coarse_tol: of the
  /// exploring ones (see useCoarse), 0 for none.
  TrajectoryObjective(const multibody::Model& model, DesignSpace design, TargetPoints target, double tol = 1e-9,
                      double coarse_tol = 1e-6);
  ~TrajectoryObjective();
  /// Mean squared distance at design x; grad (same size as x) if not empty.
  double operator()(std::span<const double> x, std::span<double> grad);
  /// A path without timing: its instants' variables (nullptr for a timed target).
  const FreeTiming* timing() const { return timing_ ? &*timing_ : nullptr; }
  /// Every variable from the parameters' part of x: for a path, the instants
  /// where the design's path passes nearest the target points in order
  /// (simulated on the model's own samples); x itself for a timed target.
  std::vector<double> withInstants(std::span<const double> x);
  /// A path: the last evaluation's instants within the cycle, and how far
  /// its points spread beyond one cycle [s] (0: visited in order).
  const std::vector<double>& lastInstants() const { return wrapped_; }
  double lastOrderExcess() const { return order_excess_; }
  /// Impose the Grashof crank-rocker conditions (s + l <= p + q, the crank
  /// the shortest link) as residuals [length] that are zero where they hold;
  /// a four-bar model only (std::invalid_argument otherwise).
  void requireGrashofCrank();
  /// Impose these requirements (a four-bar model only; std::invalid_argument
  /// otherwise). A transmission angle's shortfall counts as a length: its
  /// cosine's excess times 10 times the model's size.
  void require(const DesignRequirements& q);
  const DesignRequirements& requirementsAsked() const { return asked_; }
  /// Whether the parameters' part of x meets the requirements and its motion
  /// completes the model's span: what a path's random starts are drawn from.
  bool feasible(std::span<const double> x);
  /// A path: the output point over the model's samples at the parameters'
  /// part of x (S x 2), if x meets the requirements and completes the cycle.
  bool curve(std::span<const double> x, Eigen::MatrixXd& points);
  /// A path: the placement the design variables allow (placement.hpp),
  /// detected at the first design asked with (a feasible one).
  const Placement& placement(std::span<const double> x);
  /// Residuals (Ehat_k - E_k) / sqrt(K), x then y per point, so |r|^2 is the
  /// objective, and their Jacobian if J; false (r, J untouched) if x is singular.
  bool residuals(std::span<const double> x, Eigen::VectorXd& r, Eigen::MatrixXd* J);
  /// Evaluate at the coarse tolerance (about 2x cheaper; on the reference
  /// four-bar within 7e-5 mm RMSE, a test) while true: for the way towards a
  /// solution, not its end.
  void useCoarse(bool on) { coarse_ = on && coarsePlain_; }
  /// Whether the last evaluation's design completed the motion.
  bool lastComplete() const { return complete_; }
  /// The last evaluation: target points reached, their sum of squared
  /// errors (without the penalty of those not reached), and the run.
  long lastReached() const { return reached_; }
  double lastSse() const { return sse_; }
  const multibody::SimulationSummary& lastSummary() const { return r_.summary; }
  long calls() const { return calls_; }
  const DesignSpace& design() const { return design_; }
  const TargetPoints& target() const { return target_; }
  const multibody::Model& model() const { return model_; }
  /// Penalty per unreached point [length^2].
  double penalty() const { return penalty_; }

 private:
  const multibody::Model& model_;
  DesignSpace design_;
  TargetPoints target_;
  std::unique_ptr<multibody::Simulator> plain_, sens_, coarsePlain_, coarseSens_;
  bool coarse_ = false;
  multibody::Simulator& simulator(bool sensitivities) {
    return sensitivities ? *(coarse_ ? coarseSens_ : sens_) : *(coarse_ ? coarsePlain_ : plain_);
  }
  multibody::SimulationResult r_;
  double penalty_ = 0;
  long calls_ = 0;
  Eigen::Index skip_ = 0;  ///< 1 if the simulation starts at t0 before the first target instant
  bool complete_ = true;
  long reached_ = 0;
  double sse_ = 0;
  Eigen::VectorXd req_;  // the requirements' residuals of the last evaluation
  Eigen::MatrixXd req_jac_;
  // free timing
  std::optional<FreeTiming> timing_;
  std::unique_ptr<multibody::Simulator> samples_;  // the model's own instants, for withInstants
  multibody::SimulationResult samples_run_;
  std::optional<Placement> placement_;
  int out_body_ = 0, out_att_ = 0;                  // the output point's moving body and attachment
  std::vector<double> wrapped_;
  double order_excess_ = 0;
  Eigen::VectorXd err_;  // (2 K + 1) errors x, y per point, then the order residual
  Eigen::MatrixXd jac_;  // their Jacobian in every variable
  bool evaluatePath(std::span<const double> x, bool derivatives);
  std::optional<FourBarShape> four_bar_;  // the model's, when a requirement is imposed
  DesignRequirements asked_;
  std::array<double, 2> travel_{};  // the crank's, for the transmission angle
  int requirementRows() const {
    return (asked_.grashof_crank ? 2 : 0) + (asked_.grashof_margin ? 1 : 0) + (asked_.min_transmission_deg ? 2 : 0);
  }
  /// The requirements' residuals at x -> r (requirementRows()), their
  /// Jacobian in every variable -> J's rows from `row` (when J).
  void requirements(std::span<const double> x, double* r, Eigen::MatrixXd* J, Eigen::Index row) const;
  void setUpPath(multibody::SimulatorOptions o, double tol, double coarse_tol);
  void setPenalty();
  void makeSimulators(multibody::SimulatorOptions o, double tol, double coarse_tol);
};

struct SolverOptions {
  /// NLopt name (LD_SLSQP, ...) or LM (mechsynth's Levenberg-Marquardt on the
  /// residuals, local methods only); empty: the method's default
  std::string algorithm;
  int max_evals = 300;         ///< local methods
  int global_evals = 3000;     ///< the global search's budget before the local polish
  int global_restarts = 3;     ///< further global searches (other seeds; a path's: rounds) while not converged
  /// Random starts of each multistart round of the global method (its odd
  /// restarts); 0: 16. A path without timing: the descents of each round,
  /// from the best of 40 times as many screened designs; 0: 24.
  int multistarts = 0;
  double stop_rmse = 1e-7;     ///< stop when the RMSE falls below this [length]
  /// local methods and the global search: descend at the objective's coarse
  /// tolerance down to this RMSE [length] first (0: never coarse)
  double coarse_rmse = 1e-3;
  uint64_t seed = 1;           ///< stochastic global methods
  /// The distinct designs the descents found to return, best first
  /// (SynthesisResult::solutions); a path's search runs until it has as many
  /// (on an exact target, as many at the target), or its rounds end.
  int solutions = 1;
  /// A path's search on an inexact target stops at the end of a round once
  /// two descents from different starts (one from a uniform draw) end at its
  /// best objective (SynthesisStop::Agreed); true runs every round instead
  /// (a reference to measure that rule against).
  bool exhaustive = false;
  int candidates = 16;  ///< a path index's nearest designs the surrogate and hybrid methods start from
  std::optional<std::vector<double>> start;  ///< local methods; default the centre of the bounds
};

/// Why a method stopped, for programs; SynthesisResult::termination says it
/// for people (every stage of the method, in order). The reason is the last
/// stage's, except that a design that cannot complete the motion is Singular.
enum class SynthesisStop {
  TargetReached,    ///< the RMSE fell to SolverOptions::stop_rmse
  Converged,        ///< the design or the objective stopped changing (a local minimum, or round-off)
  NoiseLevel,       ///< an inexact dense target: a minimum whose residuals are indistinguishable from noise
  Agreed,           ///< an inexact target: two descents from different starts ended at the same best minimum
  BudgetUsed,       ///< the evaluation budget (or an inner iteration limit) ran out first
  NetworkEstimate,  ///< the surrogate's prediction, not refined
  Singular,         ///< the design stops at a dead centre before the target's end
  Failed,           ///< the optimiser failed or was stopped
};
const char* synthesisStopName(SynthesisStop s);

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
  long reached = 0;       ///< target points reached (all unless singular)
  std::string singular_cause;  ///< the run's cause and time, when singular
  long simulator_calls = 0;
  double wall_s = 0;
  /// A path's surrogate and hybrid: the candidate designs of the network or
  /// index, and how many of them complete the cycle (the others are dropped).
  int candidates = 0, candidates_complete = 0;
  std::vector<Solution> solutions;  ///< the best distinct designs found, best first (the result among them)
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
SynthesisResult synthesise(TrajectoryObjective& f, Method method, const SolverOptions& o,
                           const surrogate::SurrogateModel* network = nullptr, const PathIndex* index = nullptr,
                           const TrajectoryIndex* nearest = nullptr);

}  // namespace mechsynth::synth
