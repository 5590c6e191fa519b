// The objective of trajectory synthesis: the mean squared distance between
// the target's points and the design's simulated ones [length^2], scored by
// the real simulator; its gradient and the residuals' Jacobian come from the
// IDAS sensitivities. A design the engine cannot complete (a dead centre on
// the way) is scored by the points it reached plus a fixed penalty per point
// it did not reach: finite, never NaN, and worse than any completed design
// near the target.
//
// Evaluations are const, as Ceres' CostFunction::Evaluate: each returns what
// it found, and the objective keeps no "last evaluation". Its simulators are
// its workspace, so one objective serves one thread at a time.
#pragma once

#include <array>
#include <cmath>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "mechsynth/multibody/integrator/simulator.hpp"
#include "mechsynth/synth/synthesis/design_space.hpp"
#include "mechsynth/synth/synthesis/free_timing.hpp"
#include "mechsynth/synth/synthesis/path_defects.hpp"
#include "mechsynth/synth/synthesis/placement.hpp"
#include "mechsynth/synth/synthesis/target_csv.hpp"

namespace mechsynth::synth {

/// The tolerance an evaluation simulates at: the scoring one, or the coarse
/// one (about 2x cheaper; on the reference four-bar within 7e-5 mm RMSE, a
/// test) for the way towards a solution, not its end.
enum class Accuracy { Scoring, Coarse };

/// One evaluation of the objective: its value and what a result reports of it.
struct Evaluation {
  double objective = 0;   ///< mean squared error, a point not reached at the penalty [length^2]
  bool complete = true;   ///< the design completed the motion
  long reached = 0;       ///< target points reached
  double sse = 0;         ///< their sum of squared errors, without the penalty [length^2]
  std::vector<double> instants;  ///< a path's: each point's instant within the cycle [s]
  double order_excess = 0;       ///< a path's: how far its points spread beyond one cycle [s] (0: in order)
  multibody::SimulationSummary summary;  ///< the run
  /// The RMSE over the points reached [length] (NaN if none).
  double rmse() const { return reached > 0 ? std::sqrt(sse / static_cast<double>(reached)) : std::nan(""); }
};

class TrajectoryObjective {
 public:
  /// tol: IDAS rtol (atol: rtol times the model's size) of the scoring simulations; coarse_tol: of the
  /// exploring ones (Accuracy::Coarse), 0 for none.
  TrajectoryObjective(const multibody::Model& model, DesignSpace design, TargetPoints target, double tol = 1e-9,
                      double coarse_tol = 1e-6);
  ~TrajectoryObjective();
  /// Mean squared distance at design x; grad (same size as x) if not empty.
  double operator()(std::span<const double> x, std::span<double> grad, Accuracy a = Accuracy::Scoring) const;
  /// The objective at x, scored, with what a result reports of it.
  Evaluation evaluate(std::span<const double> x) const;
  /// Residuals (Ehat_k - E_k) / sqrt(K), x then y per point, so |r|^2 is the
  /// objective, and their Jacobian if J; false (r, J untouched) where the
  /// design does not complete the motion.
  bool residuals(std::span<const double> x, Eigen::VectorXd& r, Eigen::MatrixXd* J,
                 Accuracy a = Accuracy::Scoring) const;
  /// A path without timing: its instants' variables (nullptr for a timed target).
  const FreeTiming* timing() const { return timing_ ? &*timing_ : nullptr; }
  /// Every variable from the parameters' part of x: for a path, the instants
  /// where the design's path passes nearest the target points in order
  /// (simulated on the model's own samples); x itself for a timed target.
  std::vector<double> withInstants(std::span<const double> x) const;
  /// Impose the Grashof crank-rocker conditions (s + l <= p + q, the crank
  /// the shortest link) as residuals [length] that are zero where they hold;
  /// a four-bar model only (std::invalid_argument otherwise).
  void requireGrashofCrank();
  /// Impose these requirements (a four-bar model only; std::invalid_argument
  /// otherwise). A transmission angle's shortfall and a Grashof margin's
  /// count as lengths: the cosine's excess, or the margin's as a share of the
  /// longest link, times 100 times the model's size.
  void require(const DesignRequirements& q);
  const DesignRequirements& requirementsAsked() const { return asked_; }
  /// Whether the parameters' part of x meets the requirements and its motion
  /// completes the model's span: what a path's random starts are drawn from.
  bool feasible(std::span<const double> x) const;
  /// A path: the output point over the model's samples at the parameters'
  /// part of x (S x 2), if x meets the requirements and completes the cycle.
  bool curve(std::span<const double> x, Eigen::MatrixXd& points) const;
  /// A path: the placement the design variables allow (placement.hpp),
  /// detected at the first design asked with (a feasible one).
  const Placement& placement(std::span<const double> x) const;
  /// Simulations run so far.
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
  multibody::Simulator& simulator(bool sensitivities, Accuracy a) const {
    const bool coarse = a == Accuracy::Coarse && coarsePlain_;
    return sensitivities ? *(coarse ? coarseSens_ : sens_) : *(coarse ? coarsePlain_ : plain_);
  }
  double penalty_ = 0;
  Eigen::Index skip_ = 0;  ///< 1 if the simulation starts at t0 before the first target instant
  // free timing
  std::optional<FreeTiming> timing_;
  std::unique_ptr<multibody::Simulator> samples_;  // the model's own instants, for withInstants
  int out_body_ = 0, out_att_ = 0;                  // the output point's moving body and attachment
  std::optional<FourBarShape> four_bar_;  // the model's, when a requirement is imposed
  DesignRequirements asked_;
  std::array<double, 2> travel_{};  // the crank's, for the transmission angle
  // The workspace of an evaluation, kept to reuse its storage.
  mutable long calls_ = 0;
  mutable multibody::SimulationResult run_, samples_run_;
  mutable Eigen::VectorXd err_, req_;  // a path's (2 K + 1) errors and order residual; the requirements'
  mutable Eigen::MatrixXd jac_, req_jac_;
  mutable std::optional<Placement> placement_;

  double score(std::span<const double> x, std::span<double> grad, Accuracy a, Evaluation* e) const;
  double scoreTimed(std::span<const double> x, std::span<double> grad, Accuracy a, Evaluation* e) const;
  /// A path's errors and their Jacobian (when derivatives) -> err_, jac_; true if the design completes the cycle.
  bool evaluatePath(std::span<const double> x, bool derivatives, Accuracy a, Evaluation& e) const;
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

}  // namespace mechsynth::synth
