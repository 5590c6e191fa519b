// The Simulator's state and its parts (internal to multibody: it holds
// SUNDIALS types). simulator.cpp makes it, simulator_setup.cpp creates the
// IDAS session and holds the callbacks into the equations,
// simulator_run.cpp integrates one run.
#pragma once

#include <exception>
#include <span>
#include <string>
#include <vector>

#include <idas/idas.h>
#include <nvector/nvector_serial.h>

#include "mechsynth/common/errors.hpp"
#include "mechsynth/multibody/dae/equations.hpp"
#include "mechsynth/multibody/integrator/idas_session.hpp"
#include "mechsynth/multibody/integrator/output_sampler.hpp"
#include "mechsynth/multibody/integrator/simulator.hpp"
#include "mechsynth/multibody/integrator/singularity_monitor.hpp"
#include "mechsynth/multibody/integrator/step_history.hpp"

namespace mechsynth::multibody {

/// IDAS's name of a return flag.
std::string idasFlagName(int flag);

struct Simulator::Impl {
  const Model& model;
  SimulatorOptions opt;
  Equations eq;
  std::vector<int> sens;
  std::vector<double> times;
  bool sparse = false;  // KLU, for models of more than 60 unknowns unless told
  EquationsData data;   // the equations' state in this run
  SingularityMonitor monitor;
  OutputSampler sampler;
  Geometry geo;

  IdasSession session;      // every SUNDIALS object of the run, freed with it
  // the session's objects by their SUNDIALS names
  SUNContext& ctx = session.ctx;
  void*& ida = session.ida;
  N_Vector &y = session.y, &yp = session.yp, &ytmp = session.ytmp, &id = session.id, &atol = session.atol;
  N_Vector *&yS = session.yS, *&ypS = session.ypS, *&atolS = session.atolS;
  SUNMatrix& A = session.A;
  SUNLinearSolver& LS = session.LS;
  SUNNonlinearSolver &NLS = session.NLS, &NLSsens = session.NLSsens;
  Eigen::VectorXd atol_y;   // (n) absolute tolerances of the unknowns
  std::exception_ptr error;
  std::vector<const double*> sens_in, sens_rate_in;
  std::vector<double*> sens_out;
  // Sparse pattern of each dynamic form (equations.hpp): slot of each
  // Jacobian entry in emission order, and the CSC arrays.
  struct Pattern {
    std::vector<int> slot;
    std::vector<sunindextype> colptr, rowval;
  };
  Pattern patterns[2];
  SUNMatrix& A_damped = session.A_damped;
  SUNLinearSolver& LS_damped = session.LS_damped;

  Impl(const Model& m, const SimulatorOptions& o);

  /// What a run records is held in memory: refuse up front, with the sizes,
  /// a run that would hold more than kRecordingBudget (10,000,000 samples
  /// of three outputs, or with sensitivities, would end in bad_alloc).
  void checkRecordingBudget() const;

  void check(int flag, const char* what) {
    if (flag < 0) throw common::NumericalFailure(std::string("IDAS: ") + what + " failed: " + idasFlagName(flag));
  }

  static Impl& self(void* user) { return *static_cast<Impl*>(user); }

  // IDAS's messages go into the summary, not to stderr.
  std::string ida_message;
  static void errorHandler(int, const char*, const char* function, char* msg, void* user) {
    self(user).ida_message = std::string(function) + ": " + msg;
  }

  static int res(realtype t, N_Vector y, N_Vector yp, N_Vector r, void* user);

  static int jacDense(realtype t, realtype cj, N_Vector y, N_Vector yp, N_Vector, SUNMatrix J, void* user, N_Vector,
                      N_Vector, N_Vector);

  static int jacSparse(realtype t, realtype cj, N_Vector y, N_Vector yp, N_Vector, SUNMatrix J, void* user, N_Vector,
                       N_Vector, N_Vector);

  static int resS(int ns, realtype t, N_Vector y, N_Vector yp, N_Vector, N_Vector* yS, N_Vector* ypS,
                  N_Vector* rS, void* user, N_Vector, N_Vector, N_Vector);

  Pattern buildSparsePattern(DynamicForm form);

  /// The linear solver of the form (KLU: each form has its pattern).
  void useForm(DynamicForm form);

  void create();
  /// The linear solver (dense or KLU, each dynamic form its pattern) and, in
  /// kinematic analysis, the nonlinear one.
  void createSolvers();
  /// The sensitivity vectors, their tolerances and solver.
  void createSensitivities();

  Eigen::VectorXd start_y, start_yp, start_ypp;  // the run's initial values (members: buffers reused)
  std::vector<Eigen::VectorXd> start_s, start_sp;
  StepHistory history;  // the last step ends: the interpolant, and the state a failure reports on
  std::vector<const double*> s_n, s_pred, sp_pred;  // IDAS's sensitivity vectors at a step's end

  /// Hands the sampler s and s' at the step's end tn from IDAS's corrector.
  void loadSensitivityEnd(double tn);

  /// The counters since IDAS's last (re)initialisation added to s's.
  void fillCounters(SimulationSummary& s);

  /// Dynamic analysis: goes on from the step's end t in the other form
  /// (equations.hpp), from IDAS's state there; mu and the algebraic rates
  /// restart at 0, the damped form's delta and w are set from the state.
  void switchForm(DynamicForm form, double t, SimulationSummary& sum, double next_stop);
  /// A passage begins at t: its record, the rows nearly dependent named.
  void beginPassage(SimulationSummary& sum, double t);
  static constexpr double kDampingFraction = 1e-10;
  // The smallest singular value of the row-normalised Phi_q (dof.hpp) at
  // which the damped form takes over, and at which GGL resumes.
  static constexpr double kEnterDamped = 1e-3, kLeaveDamped = 1e-2;
  // and below which a failure of the GGL corrector is taken for its singularity
  static constexpr double kFailedNear = 0.1;
  // Constraint violation, in tolerances, at which the damped form gives up.
  static constexpr double kLostConstraint = 1e4;

  void run(std::span<const double> p, SimulationResult& r);
  /// r's arrays resized to `rows` instants, what they hold kept.
  void sizeResult(SimulationResult& r, Eigen::Index rows) const;
  /// The run's geometry, initial values and IDAS's restart; false (the
  /// summary saying why) if the run stops before its first step.
  bool startRun(std::span<const double> p, SimulationSummary& sum);
  /// IDAS's steps, the outputs recorded from row on; IDAS's last flag.
  int integrate(SimulationResult& r, Eigen::Index& row);
  /// Dynamic analysis after a step at tret: into the damped form near a
  /// singular configuration, back once past it; true if the motion cannot pass.
  bool passSingular(double tret, SimulationSummary& sum, double next_stop);
  void enterDamped(double t, SimulationSummary& sum, double next_stop);
  /// The summary's counters, flag and stop reason once the steps end.
  void concludeRun(SimulationSummary& sum, int flag, Eigen::Index row);
  bool floored = false;       ///< the step floor set (after the first steps)
  bool to_outputs = false;    ///< IDAS stops at every output time
  double damped_since = 0.0;  ///< when the damped form last took over [s]

  double min_step = 0;  ///< the floor of the step size [s]

  /// The first step: opt.initial_step if set; otherwise (kinematic analysis)
  /// the step whose first-order error h^2/2 |y''| is a fixed fraction of the
  /// tolerance, in IDAS's weights 1 / (rtol |y| + atol). A fixed small step
  /// spends steps growing (by at most 4x each) for no smaller error; near a
  /// dead centre, where y'' is large, this starts smaller.
  double firstStep(const Eigen::VectorXd& y_0, const Eigen::VectorXd& ypp_0) const;
};

}  // namespace mechsynth::multibody
