// The singularity monitor of a run: the measure of Phi_q after every step,
// relative to its value at the start (so that it does not depend on the
// mechanism's size), and the search for a dead centre ahead.
//   dense solver:  the row-normalised determinant (dof.hpp), read from the
//                  step's own factorisation when it is far from singular;
//   KLU (kinematic): the reciprocal condition number estimated from the
//                  step's factors (klu_condest, linear in the model's size)
//                  and the sign of det Phi_q, whose change between two steps
//                  is a dead centre crossed within one step.
// A run stops as singular below SimulatorOptions::singular_threshold.
// Internal to multibody: it reads the SUNDIALS solver's factors.
#pragma once

#include <string>
#include <vector>

#include <sundials/sundials_linearsolver.h>
#include <sundials/sundials_matrix.h>

#include "mechsynth/multibody/dae/dof.hpp"
#include "mechsynth/multibody/dae/equations.hpp"
#include "mechsynth/multibody/integrator/dense_linear_solver.hpp"
#include "mechsynth/multibody/integrator/simulator.hpp"
#include "mechsynth/multibody/integrator/step_history.hpp"

namespace mechsynth::multibody {

class SingularityMonitor {
 public:
  SingularityMonitor(const Equations& eq, EquationsData& data, const SimulatorOptions& opt, bool sparse)
      : eq_(eq), data_(data), opt_(opt), sparse_(sparse) {}

  /// Phi_q(q0)'s rank at the start. With KLU, a well-conditioned start is
  /// found so from a sparse factorisation and the dense row-by-row analysis
  /// (cubic in the model's size) runs only to name the row of a deficient one.
  DofReport startRank(const Geometry& geo) const;
  /// A run starts at (t0, y0) and ends at t1: the reference values reset.
  void start(const Geometry& geo, double t0, double t1, const double* y0);
  /// The measure after the step to t (state y), from the solver's factors where it can.
  double afterStep(double t, const double* y, SUNLinearSolver LS, SUNMatrix A);
  /// The measure at the last step evaluated afresh (after the integrator failed).
  double afresh(double t, const double* y, SUNLinearSolver LS, SUNMatrix A);
  /// After the step to t whose measure sum.singularity_measure is: true, with
  /// the summary saying where, if the motion runs into a dead centre before
  /// the span ends (kinematic analysis, dense solver).
  bool foldAhead(double t, const StepHistory& history, SimulationSummary& sum);
  /// Why a run whose measure fell to `measure` stopped.
  std::string stopCause(double measure) const { return crossing_.empty() ? singularCause(measure) : crossing_; }
  static std::string singularCause(double measure);
  /// Dynamic analysis: about the smallest singular value of the row-normalised
  /// Phi_q at the last measure (dof.hpp), 1 at a regular start.
  double smallest() const { return smallest_; }
  /// Dynamic analysis: the rows (Constraints' numbering) whose pivot was below
  /// kNearlyDependent at the last measure.
  const std::vector<int>& nearlyDependentRows() const { return weak_; }
  static constexpr double kNearlyDependent = 1e-2;

 private:
  bool sparseKinematic() const { return sparse_ && eq_.analysis() == Analysis::Kinematic; }
  double stepMeasure(double t, SUNLinearSolver LS, SUNMatrix A);
  double rawMeasure(double t, const double* y);

  static constexpr double kWellConditionedStart = 1e-11;
  const Equations& eq_;
  EquationsData& data_;  // the run's, shared with the simulator
  const SimulatorOptions& opt_;
  bool sparse_ = false;
  const Geometry* geo_ = nullptr;
  double t0_ = 0.0, t1_ = 0.0;
  double measure0_ = 1.0;  // the dense measure at the start
  double smallest_ = 1.0;  // dynamic analysis: the last measure's smallest singular value
  std::vector<int> weak_;  // and its nearly dependent rows
  double rcond0_ = 0.0;    // KLU: the first step's reciprocal condition number
  int det_sign_ = 0;       // KLU: sign det Phi_q at the last step, and when
  double det_sign_t_ = 0.0;
  std::string crossing_;   // a sign change seen: where
  double prev_t_ = 0.0, prev_measure_ = 1.0, next_fold_try_ = 0.0;
};

// once per step: inline
inline double SingularityMonitor::afterStep(double t, const double* y, SUNLinearSolver LS, SUNMatrix A) {
  if (sparseKinematic()) return stepMeasure(t, LS, A);
  // the dense kinematic solver's last factorisation of Phi_q (possibly a
  // few steps old) holds the measure: evaluate afresh only when it is close
  if (eq_.analysis() == Analysis::Kinematic && !sparse_) {
    const double m = smallDenseMeasure(LS) / measure0_;
    if (m > 1e3 * opt_.singular_threshold) return m;
  }
  return rawMeasure(t, y) / measure0_;
}

}  // namespace mechsynth::multibody
