// Simulator: integrates a Model's equations with SUNDIALS IDAS and, on
// request, their forward sensitivities with respect to chosen parameters.
//
// Kinematic analysis (DOF = 0): y = q, F = Phi(q, t) = 0 (all algebraic;
//   Jacobian Phi_q; sensitivity residual Phi_q s + Phi_p), where q leaves out
//   the bodies that the drivers prescribe outright (a driven crank pinned to
//   ground; prescribed.hpp): they move in closed form, with their rows.
// Dynamic analysis (DOF > 0), stabilised index-2 GGL form, y = [q, v, lambda, mu]:
//   q' - v - Phi_q^T mu = 0,  M v' + Phi_q^T lambda - Q = 0,
//   Phi_q v + Phi_t = 0,      Phi = 0,
//   with lambda, mu algebraic and excluded from the error test. Its Jacobian
//   is singular where Phi_q loses rank; a free motion that its inertia
//   carries through such an instant (the bars of a parallelogram lying flat)
//   passes it in the damped form (equations.hpp): when the smallest singular
//   value of the row-normalised Phi_q falls below 1e-3 (or the GGL corrector
//   fails near one) IDAS restarts from the last step in that form, and again
//   in GGL once it is back above 1e-2, from the state projected onto the
//   constraints. A motion that cannot pass (a driver pushing into a dead
//   centre) leaves its constraints, or fails, and stops as singular there.
// Initial values come from the geometry at t0 (every parameter set is
// assembled there by construction); initial velocities are the consistent
// ones of least kinetic energy, and all initial sensitivities are exact
// derivatives of that construction (dual numbers).
// SUNDIALS stays private to simulator.cpp.
#pragma once

#include <memory>
#include <span>
#include <string>
#include <vector>

#include "mechsynth/multibody/model/model.hpp"

namespace mechsynth::multibody {

enum class LinearSolverKind { Auto, Dense, Sparse };

struct SimulatorOptions {
  /// Relative tolerance; 0: the analysis's default, defaultTolerance().
  /// Kinematic analysis corrects exactly at every step (fresh_newton.hpp), so
  /// its errors are several times smaller than the tolerance's: at 4e-9 E of
  /// the reference four-bar stays within 1.4e-7 mm of the closed form and its
  /// sensitivities within 4.1e-7 of rms |J| (bench engine, 200 sets). The
  /// dynamic GGL form needs 1e-9 for energy within 1e-6 over 10 s.
  double rtol = 0.0;
  /// Absolute tolerance on lengths [model length unit]; 0: rtol times the
  /// model's size (Model::lengthScale()), so that accuracy does not depend on
  /// the unit lengths are written in. Angles get atol / lengthScale [rad],
  /// rates the same per second; the sensitivities with respect to p_k get
  /// these divided by 1 % of p_k's scale (max(|nominal|, range width)).
  double atol = 0.0;
  double atol_multipliers = 1e3; ///< absolute tolerance on lambda and mu (loose, see design)
  bool sensitivities = false;    ///< compute d(outputs)/dp
  std::vector<std::string> sens_parameters;  ///< names; empty: every parameter
  bool body_sensitivities = true;  ///< also record d q / dp (not only d outputs / dp)
  /// Kinematic analysis: also record q and q' (false: only the output points,
  /// interpolated from their own body's coordinates; q and v stay empty).
  bool record_bodies = true;
  /// Kinematic analysis: bodies that the drivers prescribe outright (a driven
  /// crank pinned to ground) move in closed form instead of being integrated
  /// (prescribed.hpp). false integrates every body, as a reference.
  bool eliminate_prescribed = true;
  LinearSolverKind linear_solver = LinearSolverKind::Auto;  ///< Auto: dense up to 60 unknowns
  /// [s]; 0: kinematic analysis sizes it from y''(t0) and the tolerance,
  /// dynamic analysis takes 1e-5.
  double initial_step = 0.0;
  /// Kinematic analysis: IDAS keeps its step until the error test allows
  /// this growth factor (IDAS's default 2 holds a step that could grow 1.9x
  /// for many steps); then it grows by up to max_step_growth. 1.2 and 4 take
  /// fewer steps on the reference four-bar at a smaller error. The dynamic
  /// GGL form keeps IDAS's 2 and 2: with frequent step changes its error
  /// test fails on a four-bar swinging under gravity.
  double step_growth_threshold = 1.2;
  double max_step_growth = 4.0;
  /// End a step at every output instant (IDAS's stop time moved from each
  /// to the next): the outputs are then the corrector's own solution, not an
  /// interpolant's, so they and their derivatives are smooth in the
  /// parameters and the instants at any tolerance (interpolated outputs carry
  /// an error of the tolerance's size that changes with the step sequence,
  /// which held a path's descent at RMSE 3e-7 mm at rtol 1e-9). For a few
  /// outputs at instants that move between runs; costs a step per output.
  bool step_to_outputs = false;
  long max_steps = 200000;
  double min_step_fraction = 1e-9;  ///< smallest step, as a fraction of the span
  /// Singular when sqrt(det(G G^T)) of the row-normalised Phi_q falls below
  /// this fraction of its value at the start.
  double singular_threshold = 1e-6;
  /// Kinematic analysis, dense solver: once the measure falls below this
  /// (and again at each further quarter), Newton's method looks for the dead
  /// centre ahead (fold.hpp); one found within the span ends the run there,
  /// instead of after the many small steps that lead to it. 0: never.
  double fold_trigger = 0.5;
  std::vector<double> times;     ///< output instants [s]; empty: the model's span
  bool isValid(std::string* why) const;
  static double defaultTolerance(Analysis a) { return a == Analysis::Kinematic ? 4e-9 : 1e-9; }
  /// This with rtol and atol resolved for the model: rtol 0 becomes the
  /// analysis's default, atol 0 becomes rtol times the model's size.
  SimulatorOptions resolved(const Model& model) const {
    SimulatorOptions o = *this;
    if (o.rtol == 0.0) o.rtol = defaultTolerance(model.analysis());
    if (o.atol == 0.0) o.atol = o.rtol * model.lengthScale();
    return o;
  }
  /// The output points alone (and their sensitivities, if asked): what a
  /// training set, a loss or a fit needs, and the fastest way to get it.
  static SimulatorOptions outputsOnly() {
    SimulatorOptions o;
    o.body_sensitivities = false;
    o.record_bodies = false;
    return o;
  }
};

/// How a run ended, derived from its StopReason (Drake's SimulatorStatus:
/// one stored outcome, its kinds read from it).
enum class Termination { Success, Singular, Failure };

/// Why a run ended before the span's end (None on success), typed, so that
/// callers count and branch on it; SimulationSummary::cause says it in words.
enum class StopReason {
  None,
  NonFiniteParameter,     ///< a parameter is NaN or infinite (Failure)
  DegenerateGeometry,     ///< the geometry cannot be built: a dyad that does not close, ... (Singular)
  SingularAtStart,        ///< Phi_q loses rank at t0 (Singular)
  SingularConfiguration,  ///< a dead centre or lost assembly on the way (Singular)
  IntegratorFailure,      ///< IDAS failed away from any singularity (Failure)
  StoppedEarly,           ///< the last output time was not reached (Failure)
};
/// "dead centre or lost assembly", "integrator failure", ...: the reason as
/// the dataset counts it.
const char* stopReasonName(StopReason r);
/// The termination a reason means: None succeeds, the geometry's and the
/// configuration's singularities are Singular, the rest Failure.
constexpr Termination terminationOf(StopReason r) {
  switch (r) {
    case StopReason::None: return Termination::Success;
    case StopReason::DegenerateGeometry:
    case StopReason::SingularAtStart:
    case StopReason::SingularConfiguration: return Termination::Singular;
    case StopReason::NonFiniteParameter:
    case StopReason::IntegratorFailure:
    case StopReason::StoppedEarly: return Termination::Failure;
  }
  return Termination::Failure;
}

struct SimulationSummary {
  StopReason reason = StopReason::None;  ///< the one stored outcome
  Termination termination() const { return terminationOf(reason); }
  Analysis analysis = Analysis::Kinematic;
  std::string cause;          ///< empty on success
  std::string ida_flag;       ///< IDAS return flag name
  double t_end = 0.0;         ///< last time reached [s]
  /// Each driver's joint at t_end, in the model's driver order: an angle [rad],
  /// or for a linear driver (driver_slides[d]) a slide [length].
  std::vector<double> driver_positions;
  std::vector<bool> driver_slides;
  double singularity_measure = 0.0;   ///< at t_end, relative to t0
  long steps = 0, residual_evals = 0, jacobian_evals = 0, linear_setups = 0;
  long newton_iterations = 0, newton_failures = 0, error_test_failures = 0;
  int last_order = 0;  ///< BDF order of the last step
  /// Dynamic analysis: each singular configuration passed in the damped form
  /// (equations.hpp): from when to when [s], the smallest singular value of the
  /// row-normalised Phi_q where it began, and the rows nearly dependent there.
  struct SingularPassage {
    double t_enter = 0.0, t_leave = 0.0, smallest = 0.0;
    std::vector<std::string> rows;
  };
  std::vector<SingularPassage> passages;
  int singularPassages() const { return static_cast<int>(passages.size()); }
  double rtol = 0.0;         ///< the run's relative tolerance
  double atol_length = 0.0;  ///< its absolute tolerance on lengths [length]
  double atol_angle = 0.0;   ///< and on angles [rad]
  long sens_newton_iterations = 0, sens_residual_evals = 0;
  double wall_s = 0.0;
  bool ok() const { return reason == StopReason::None; }
  std::string briefReport() const;
};

/// The output points' sensitivities, one nt x (2 outputs) block per
/// parameter, side by side in one column-major matrix: the whole set is one
/// array (which the Python module hands to numpy without a copy), and block k
/// is columns [k c, (k + 1) c), itself contiguous.
class PointSensitivities {
 public:
  size_t size() const { return n_; }
  bool empty() const { return n_ == 0; }
  auto operator[](size_t k) { return all_.middleCols(static_cast<Eigen::Index>(k) * cols_, cols_); }
  auto operator[](size_t k) const { return all_.middleCols(static_cast<Eigen::Index>(k) * cols_, cols_); }
  /// n blocks of rows x cols; each block keeps its top-left values when only
  /// the rows change.
  void resize(size_t n, Eigen::Index rows, Eigen::Index cols) {
    n_ = n, cols_ = cols;
    all_.conservativeResize(rows, static_cast<Eigen::Index>(n) * cols);
  }
  /// Every block, rows x (cols n): element (i, c) of block k at (i, k cols + c).
  const Eigen::MatrixXd& all() const { return all_; }

 private:
  Eigen::MatrixXd all_;
  size_t n_ = 0;
  Eigen::Index cols_ = 0;
};

struct SimulationResult {
  Eigen::VectorXd t;        ///< (nt) output instants reached [s]
  Eigen::MatrixXd q;        ///< (nt x nq) body coordinates [length, rad], phi continuous
  Eigen::MatrixXd v;        ///< (nt x nq) body velocities [length/s, rad/s]
  Eigen::MatrixXd points;   ///< (nt x 2 outputs) output points, x then y [length]
  Eigen::MatrixXd lambda;   ///< (nt x nc) constraint multipliers (dynamic analysis)
  std::vector<int> sens;    ///< parameter indices of the sensitivities
  std::vector<Eigen::MatrixXd> dq;       ///< (ns) each nt x nq; empty unless body_sensitivities
  PointSensitivities dpoints;            ///< (ns) each nt x 2 outputs
  SimulationSummary summary;
};

/// The SUNDIALS version the engine was built with.
std::string sundialsVersion();

/// The most a run's recorded results may occupy [bytes]; a larger run is
/// refused up front with std::invalid_argument.
inline constexpr double kRecordingBudget = 256.0 * (1 << 20);

class Simulator {
 public:
  /// Throws std::invalid_argument when the options are not valid for the model.
  explicit Simulator(const Model& model, SimulatorOptions options = {});
  ~Simulator();
  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;

  /// One run at parameters p (np values). Never throws for a singular mechanism.
  SimulationResult run(std::span<const double> p);
  /// The same, reusing `out`'s storage (no allocation when the sizes repeat).
  void run(std::span<const double> p, SimulationResult& out);
  const Model& model() const;
  const SimulatorOptions& options() const;
  /// The instants each run is asked for [s]: options().times, or the model's span.
  const std::vector<double>& outputTimes() const;
  /// New output instants for the runs that follow, with the same first and
  /// last instant (so that the step limits derived from the span hold):
  /// what a synthesis with free timing moves. Throws std::invalid_argument.
  void setOutputTimes(const std::vector<double>& times);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mechsynth::multibody
