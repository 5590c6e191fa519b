// The simulator: the IDAS integration (its session, tolerances, linear and
// nonlinear solvers and the callbacks into the equations) composed with the
// output sampler and the singularity monitor. Callbacks never let an
// exception cross into C: they store it and return -1.
#include "mechsynth/multibody/integrator/simulator.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <sstream>
#include <stdexcept>

#include <Eigen/SparseCore>

#include <idas/idas.h>
#include <sundials/sundials_version.h>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_klu.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunmatrix/sunmatrix_sparse.h>

#include "mechsynth/multibody/integrator/condition_estimate.hpp"
#include "mechsynth/multibody/integrator/dense_linear_solver.hpp"
#include "mechsynth/multibody/dae/dof.hpp"
#include "mechsynth/multibody/dae/equations.hpp"
#include "mechsynth/multibody/integrator/fast_nvector.hpp"
#include "mechsynth/multibody/dae/fold.hpp"
#include "mechsynth/multibody/integrator/fresh_newton.hpp"
#include "mechsynth/multibody/integrator/idas_session.hpp"
#include "mechsynth/multibody/integrator/output_sampler.hpp"
#include "mechsynth/multibody/integrator/singularity_monitor.hpp"
#include "mechsynth/multibody/integrator/step_history.hpp"
#include "mechsynth/common/errors.hpp"

namespace mechsynth::multibody {

namespace {
// IDAGetReturnFlagName returns a malloc'd string that the caller frees.
std::string flagName(int flag) {
  char* name = IDAGetReturnFlagName(flag);
  std::string out = name ? name : "unknown";
  free(name);
  return out;
}
}  // namespace

bool SimulatorOptions::isValid(std::string* why) const {
  auto fail = [why](const char* msg) { return common::invalid(why, msg); };
  if (!(rtol >= 0.0) || !(atol >= 0.0) || !(atol_multipliers > 0.0))
    return fail("tolerances must be positive (or 0 for the default)");
  if (!(initial_step >= 0.0)) return fail("initial_step must be positive, or 0 (automatic)");
  if (!(step_growth_threshold >= 1.0 && max_step_growth >= step_growth_threshold))
    return fail("step growth: need 1 <= step_growth_threshold <= max_step_growth");
  if (!(min_step_fraction > 0.0 && min_step_fraction < 1e-3)) return fail("min_step_fraction must be in (0, 1e-3)");
  if (max_steps < 1) return fail("max_steps must be at least 1");
  if (!(singular_threshold >= 0.0)) return fail("singular_threshold must be non-negative");
  if (!(fold_trigger >= 0.0 && fold_trigger <= 1.0)) return fail("fold_trigger must be in [0, 1]");
  for (size_t k = 1; k < times.size(); ++k)
    if (!(times[k] > times[k - 1])) return fail("output times must increase strictly");
  return true;
}

std::string SimulationSummary::briefReport() const {
  std::ostringstream os;
  os << (analysis == Analysis::Kinematic ? "kinematic" : "dynamic") << " analysis: ";
  switch (termination()) {
    case Termination::Success: os << "completed"; break;
    case Termination::Singular: os << "SINGULAR"; break;
    case Termination::Failure: os << "FAILED"; break;
  }
  os << " at t = " << t_end << " s";
  if (!driver_positions.empty()) {
    os << " (";
    for (size_t d = 0; d < driver_positions.size(); ++d) {
      const bool slide = d < driver_slides.size() && driver_slides[d];
      os << (d ? ", " : "") << (slide ? "driver slide " : "driver angle ")
         << (slide ? driver_positions[d] : driver_positions[d] * 180.0 / M_PI) << (slide ? "" : " deg");
    }
    os << ")";
  }
  if (!cause.empty()) os << ": " << cause;
  os << "; singularity measure " << singularity_measure << " (1 at the start); " << ida_flag << ", " << steps << " steps, " << residual_evals << " residuals, " << jacobian_evals
     << " Jacobians, " << newton_iterations << " Newton iterations, " << newton_failures << " Newton failures, "
     << error_test_failures << " error-test failures, order " << last_order;
  if (sens_newton_iterations) os << ", " << sens_newton_iterations << " sensitivity Newton iterations";
  if (!passages.empty()) os << ", " << passages.size() << " singular configurations passed in the damped form";
  os << ", " << wall_s * 1e6 << " us";
  return os.str();
}

namespace {
// The options' sensitivity parameters by index (all, if none is named).
std::vector<int> sensitivityParameters(const Model& m, const SimulatorOptions& opt) {
  std::string why;
  if (!opt.isValid(&why)) throw std::invalid_argument("simulator options: " + why);
  std::vector<int> sens;
  if (!opt.sensitivities) return sens;
  if (opt.sens_parameters.empty()) {
    for (int k = 0; k < m.np(); ++k) sens.push_back(k);
  } else {
    for (const auto& name : opt.sens_parameters) {
      auto k = m.findParameter(name);
      if (!k) throw std::invalid_argument("sensitivity parameter '" + name + "' is not a parameter of the model");
      sens.push_back(k->value);
    }
  }
  if (sens.empty()) throw std::invalid_argument("sensitivities requested but the model has no parameter");
  return sens;
}

// The options' output instants, or the model's span sampled evenly.
std::vector<double> outputTimes(const Model& m, const SimulatorOptions& opt) {
  std::vector<double> times = opt.times;
  if (times.empty()) {
    const auto& sp = m.span();
    for (int k = 0; k < sp.samples; ++k) times.push_back(sp.t0 + (sp.t1 - sp.t0) * k / (sp.samples - 1));
  }
  return times;
}
}  // namespace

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

  Impl(const Model& m, const SimulatorOptions& o)
      : model(m),
        opt(o.resolved(m)),
        eq(m, opt.eliminate_prescribed),
        sens(sensitivityParameters(m, opt)),
        times(outputTimes(m, opt)),
        sparse(opt.linear_solver == LinearSolverKind::Sparse ||
               (opt.linear_solver == LinearSolverKind::Auto && eq.size() > 60)),
        data(eq.nq(), eq.nc()),
        monitor(eq, data, opt, sparse),
        sampler(m, eq, data, opt, sens, times) {
    if (times.size() < 2) throw std::invalid_argument("simulator options: need at least two output times");
    checkRecordingBudget();
    create();  // what it made before a failure is freed with the session
  }

  /// What a run records is held in memory: refuse up front, with the sizes,
  /// a run that would hold more than kRecordingBudget (10,000,000 samples
  /// of three outputs, or with sensitivities, would end in bad_alloc).
  void checkRecordingBudget() const {
    const double nq = model.nq(), outputs = 2.0 * static_cast<double>(model.outputs().size());
    const bool bodies = opt.record_bodies || eq.analysis() == Analysis::Dynamic;
    double perInstant = 1.0 + outputs + (bodies ? 2.0 * nq : 0.0) + (eq.analysis() == Analysis::Dynamic ? model.nc() : 0.0);
    perInstant += static_cast<double>(sens.size()) * (outputs + (opt.body_sensitivities ? nq : 0.0));
    const double bytes = 8.0 * perInstant * static_cast<double>(times.size());
    if (bytes > kRecordingBudget) {
      std::ostringstream msg;
      msg.precision(3);
      msg << "a run at " << times.size() << " instants would record " << bytes / (1 << 20) << " MiB ("
          << perInstant << " values per instant: time, outputs" << (bodies ? ", body coordinates and rates" : "")
          << (sens.empty() ? "" : ", sensitivities") << "), more than the " << kRecordingBudget / (1 << 20)
          << " MiB a run may hold; use fewer samples, outputs or sensitivity parameters";
      throw std::invalid_argument(msg.str());
    }
  }

  void check(int flag, const char* what) {
    if (flag < 0) throw common::NumericalFailure(std::string("IDAS: ") + what + " failed: " + flagName(flag));
  }

  static Impl& self(void* user) { return *static_cast<Impl*>(user); }

  // IDAS's messages go into the summary, not to stderr.
  std::string ida_message;
  static void errorHandler(int, const char*, const char* function, char* msg, void* user) {
    self(user).ida_message = std::string(function) + ": " + msg;
  }

  static int res(realtype t, N_Vector y, N_Vector yp, N_Vector r, void* user) {
    auto& s = self(user);
    try {
      s.eq.residual(s.data, t, serialData(y), serialData(yp), serialData(r));
      for (int k = 0; k < s.eq.size(); ++k)
        if (!std::isfinite(NV_Ith_S(r, k))) return 1;  // recoverable: IDAS cuts the step
      return 0;
    } catch (...) {
      s.error = std::current_exception();
      return -1;
    }
  }

  static int jacDense(realtype t, realtype cj, N_Vector y, N_Vector yp, N_Vector, SUNMatrix J, void* user, N_Vector,
                      N_Vector, N_Vector) {
    auto& s = self(user);
    try {
      double* data = SM_DATA_D(J);
      const sunindextype ld = SM_ROWS_D(J);
      s.eq.forEachJacobian(s.data, t, serialData(y), serialData(yp), cj, [&](int r, int c, double v) { data[c * ld + r] += v; });
      return 0;
    } catch (...) {
      s.error = std::current_exception();
      return -1;
    }
  }

  static int jacSparse(realtype t, realtype cj, N_Vector y, N_Vector yp, N_Vector, SUNMatrix J, void* user, N_Vector,
                       N_Vector, N_Vector) {
    auto& s = self(user);
    try {
      // IDAS zeroes the whole matrix, index arrays included: rewrite the pattern.
      const Pattern& pt = s.patterns[static_cast<int>(s.data.form)];
      std::copy(pt.colptr.begin(), pt.colptr.end(), SM_INDEXPTRS_S(J));
      std::copy(pt.rowval.begin(), pt.rowval.end(), SM_INDEXVALS_S(J));
      double* data = SM_DATA_S(J);
      size_t k = 0;
      s.eq.forEachJacobian(s.data, t, serialData(y), serialData(yp), cj, [&](int, int, double v) { data[pt.slot[k++]] += v; });
      return 0;
    } catch (...) {
      s.error = std::current_exception();
      return -1;
    }
  }

  static int resS(int ns, realtype t, N_Vector y, N_Vector yp, N_Vector, N_Vector* yS, N_Vector* ypS,
                  N_Vector* rS, void* user, N_Vector, N_Vector, N_Vector) {
    auto& s = self(user);
    try {
      auto& sv = s.sens_in;  // members: no allocation per call
      auto& spv = s.sens_rate_in;
      auto& out = s.sens_out;
      sv.resize(static_cast<size_t>(ns));
      spv.resize(static_cast<size_t>(ns));
      out.resize(static_cast<size_t>(ns));
      for (int k = 0; k < ns; ++k) {
        sv[static_cast<size_t>(k)] = serialData(yS[k]);
        spv[static_cast<size_t>(k)] = serialData(ypS[k]);
        out[static_cast<size_t>(k)] = serialData(rS[k]);
      }
      s.eq.sensitivityResidual(s.data, t, serialData(y), serialData(yp), ns, sv.data(), spv.data(),
                               out.data());
      return 0;
    } catch (...) {
      s.error = std::current_exception();
      return -1;
    }
  }

  Pattern buildSparsePattern(DynamicForm form) {
    // The structure does not depend on values: emit once at the nominal geometry.
    std::vector<std::pair<int, int>> entries;
    Eigen::VectorXd y0 = Eigen::VectorXd::Zero(eq.size());
    const std::vector<double> p0 = model.nominal();
    Geometry g = computeGeometry(model, p0, {});
    const DynamicForm was = data.form;
    data.setGeometry(&g);
    data.form = form;
    eq.forEachJacobian(data, 0.0, y0.data(), y0.data(), 1.0, [&](int r, int c, double) { entries.emplace_back(c, r); });
    data.setGeometry(nullptr);
    data.form = was;
    Pattern pt;
    auto& [slot, colptr, rowval] = pt;
    std::vector<std::pair<int, int>> unique = entries;
    std::sort(unique.begin(), unique.end());
    unique.erase(std::unique(unique.begin(), unique.end()), unique.end());
    colptr.assign(static_cast<size_t>(eq.size()) + 1, 0);
    rowval.clear();
    for (const auto& [c, r] : unique) {
      ++colptr[static_cast<size_t>(c) + 1];
      rowval.push_back(r);
    }
    for (size_t c = 0; c < static_cast<size_t>(eq.size()); ++c) colptr[c + 1] += colptr[c];
    slot.clear();
    for (const auto& e : entries)
      slot.push_back(static_cast<int>(std::lower_bound(unique.begin(), unique.end(), e) - unique.begin()));
    return pt;
  }

  /// The linear solver of the form (KLU: each form has its pattern).
  void useForm(DynamicForm form) {
    data.form = form;
    if (!sparse) return;
    const bool damped = form == DynamicForm::Damped;
    check(IDASetLinearSolver(ida, damped ? LS_damped : LS, damped ? A_damped : A), "IDASetLinearSolver");
    check(IDASetJacFn(ida, jacSparse), "IDASetJacFn");
    check(IDASetDeltaCjLSetup(ida, 1e-6), "IDASetDeltaCjLSetup");
  }

  void create() {
    const auto n = static_cast<sunindextype>(eq.size());
    if (SUNContext_Create(nullptr, &ctx) != 0) throw std::runtime_error("SUNContext_Create failed");
    y = newFastSerialVector(n, ctx);
    yp = N_VClone(y);
    ytmp = N_VClone(y);
    id = N_VClone(y);
    atol = N_VClone(y);
    ida = IDACreate(ctx);
    if (!ida) throw std::runtime_error("IDACreate failed");
    N_VConst(0.0, y);
    N_VConst(0.0, yp);
    check(IDAInit(ida, res, times.front(), y, yp), "IDAInit");
    check(IDASetUserData(ida, this), "IDASetUserData");
    atol_y = eq.absoluteTolerances(opt.atol, model.lengthScale(), opt.atol_multipliers);
    Eigen::Map<Eigen::VectorXd>(serialData(atol), n) = atol_y;
    if (eq.analysis() == Analysis::Dynamic) {
      Eigen::Map<Eigen::VectorXd>(serialData(id), n) = eq.differentialMask();
      check(IDASetId(ida, id), "IDASetId");
      check(IDASetSuppressAlg(ida, SUNTRUE), "IDASetSuppressAlg");
    }
    check(IDASVtolerances(ida, opt.rtol, atol), "IDASVtolerances");
    if (sparse) {
      patterns[0] = buildSparsePattern(DynamicForm::Ggl);
      A = SUNSparseMatrix(n, n, static_cast<sunindextype>(patterns[0].rowval.size()), CSC_MAT, ctx);
      LS = SUNLinSol_KLU(y, A, ctx);
      if (eq.analysis() == Analysis::Dynamic) {
        patterns[1] = buildSparsePattern(DynamicForm::Damped);
        A_damped = SUNSparseMatrix(n, n, static_cast<sunindextype>(patterns[1].rowval.size()), CSC_MAT, ctx);
        LS_damped = SUNLinSol_KLU(y, A_damped, ctx);
      }
      check(IDASetLinearSolver(ida, LS, A), "IDASetLinearSolver");
      check(IDASetJacFn(ida, jacSparse), "IDASetJacFn");
    } else {
      A = SUNDenseMatrix(n, n, ctx);
      LS = newSmallDenseSolver(static_cast<int>(n), ctx);
      check(IDASetLinearSolver(ida, LS, A), "IDASetLinearSolver");
      check(IDASetJacFn(ida, jacDense), "IDASetJacFn");
    }
    if (eq.analysis() == Analysis::Kinematic) {  // see fresh_newton.hpp
      NLS = newFreshJacobianNewton(y, ctx);
      if (!NLS) throw std::runtime_error("creating the nonlinear solver failed");
      check(IDASetNonlinearSolver(ida, NLS), "IDASetNonlinearSolver");
    }
    check(IDASetMaxNumSteps(ida, opt.max_steps), "IDASetMaxNumSteps");
    // A start 1.5e-6 rad from a dead centre needs a first step near 1e-11 s:
    // IDAS's 10 corrector failures (each cutting h by 4) stop at 4e-11 from
    // 1e-5; 20 reach it. Runs into a dead centre end by the measure first.
    check(IDASetMaxConvFails(ida, 20), "IDASetMaxConvFails");
    if (eq.analysis() == Analysis::Kinematic) {
      check(IDASetEtaFixedStepBounds(ida, 1.0, opt.step_growth_threshold), "IDASetEtaFixedStepBounds");
      check(IDASetEtaMax(ida, opt.max_step_growth), "IDASetEtaMax");
    }
    // Near a dead centre the rates grow like 1/sqrt(distance): without a floor
    // IDAS would crawl towards it in millions of steps. The floor applies once
    // the steps have grown past it (see run()).
    min_step = opt.min_step_fraction * (times.back() - times.front());
    check(IDASetErrHandlerFn(ida, errorHandler, this), "IDASetErrHandlerFn");
    // The Jacobian changes along the motion: refactor whenever cj moves at all.
    check(IDASetDeltaCjLSetup(ida, 1e-6), "IDASetDeltaCjLSetup");
    if (!sens.empty()) {
      const int ns = static_cast<int>(sens.size());
      session.ns = ns;
      yS = N_VCloneVectorArray(ns, y);
      ypS = N_VCloneVectorArray(ns, y);
      for (int k = 0; k < ns; ++k) {
        N_VConst(0.0, yS[k]);
        N_VConst(0.0, ypS[k]);
      }
      check(IDASensInit(ida, ns, IDA_STAGGERED, resS, yS, ypS), "IDASensInit");
      // d y / d p_k has y's units per p_k's: y's tolerances over a step of
      // 1 % of p_k's scale, i.e. s_k dp_k is held to y's tolerance for
      // dp_k = 0.01 max(|p_k|, range width) (docs/engineering-notes.md).
      atolS = N_VCloneVectorArray(ns, y);
      for (int k = 0; k < ns; ++k) {
        const auto& par = model.parameters()[static_cast<size_t>(sens[static_cast<size_t>(k)])];
        const double scale = std::max(std::abs(par.nominal), par.upper - par.lower);
        Eigen::Map<Eigen::VectorXd>(serialData(atolS[k]), n) = atol_y / (0.01 * (scale > 0.0 ? scale : 1.0));
      }
      check(IDASensSVtolerances(ida, opt.rtol, atolS), "IDASensSVtolerances");
      if (NLS) {
        NLSsens = newFreshJacobianNewtonSens(ns, y, sparse ? nullptr : LS, ctx);
        if (!NLSsens) throw std::runtime_error("creating the sensitivity nonlinear solver failed");
        check(IDASetNonlinearSolverSensStg(ida, NLSsens), "IDASetNonlinearSolverSensStg");
      }
    }
  }

  Eigen::VectorXd start_y, start_yp, start_ypp;  // the run's initial values (members: buffers reused)
  std::vector<Eigen::VectorXd> start_s, start_sp;
  StepHistory history;  // the last step ends: the interpolant, and the state a failure reports on
  std::vector<const double*> s_n, s_pred, sp_pred;  // IDAS's sensitivity vectors at a step's end

  /// Hands the sampler s and s' at the step's end tn from IDAS's corrector.
  void loadSensitivityEnd(double tn) {
    double t_n = 0.0, cj = 0.0;
    N_Vector *s_pred_v = nullptr, *sp_pred_v = nullptr, *s_n_v = nullptr, *sp_n_v = nullptr;
    void* user = nullptr;
    check(IDAGetNonlinearSystemDataSens(ida, &t_n, &s_pred_v, &sp_pred_v, &s_n_v, &sp_n_v, &cj, &user),
          "IDAGetNonlinearSystemDataSens");
    const size_t ns = sens.size();
    s_n.resize(ns), s_pred.resize(ns), sp_pred.resize(ns);
    for (size_t i = 0; i < ns; ++i)
      s_n[i] = serialData(s_n_v[i]), s_pred[i] = serialData(s_pred_v[i]), sp_pred[i] = serialData(sp_pred_v[i]);
    sampler.sensitivityEnd(tn, s_n.data(), s_pred.data(), sp_pred.data(), cj);
  }

  /// The counters since IDAS's last (re)initialisation added to s's.
  void fillCounters(SimulationSummary& s) {
    s.rtol = opt.rtol;
    s.atol_length = opt.atol;
    s.atol_angle = opt.atol / model.lengthScale();
    long v = 0;
    IDAGetNumSteps(ida, &v), s.steps += v;
    IDAGetNumResEvals(ida, &v), s.residual_evals += v;
    IDAGetNumJacEvals(ida, &v), s.jacobian_evals += v;
    IDAGetNumLinSolvSetups(ida, &v), s.linear_setups += v;
    IDAGetNumNonlinSolvIters(ida, &v), s.newton_iterations += v;
    IDAGetNumNonlinSolvConvFails(ida, &v), s.newton_failures += v;
    IDAGetNumErrTestFails(ida, &v), s.error_test_failures += v;
    int k = 0;
    IDAGetLastOrder(ida, &k), s.last_order = k;
    if (!sens.empty()) {
      IDAGetSensNumNonlinSolvIters(ida, &v), s.sens_newton_iterations += v;
      IDAGetSensNumResEvals(ida, &v), s.sens_residual_evals += v;
    }
  }

  /// Dynamic analysis: goes on from the step's end t in the other form
  /// (equations.hpp), from IDAS's state there; mu and the algebraic rates
  /// restart at 0, the damped form's delta and w are set from the state.
  void switchForm(DynamicForm form, double t, SimulationSummary& sum, bool floored, double next_stop) {
    fillCounters(sum);
    double h = 0.0;
    check(IDAGetLastStep(ida, &h), "IDAGetLastStep");
    int used = 0;  // 0: no step since the last (re)initialisation, whose values y and yp still hold
    check(IDAGetLastOrder(ida, &used), "IDAGetLastOrder");
    if (used > 0) {
      check(IDAGetDky(ida, t, 0, y), "IDAGetDky");
      check(IDAGetDky(ida, t, 1, yp), "IDAGetDky");
    }
    eq.changeLayout(form, serialData(y), serialData(yp));
    if (!sens.empty() && used > 0) {
      check(IDAGetSensDky(ida, t, 0, yS), "IDAGetSensDky");
      check(IDAGetSensDky(ida, t, 1, ypS), "IDAGetSensDky");
    }
    for (size_t k = 0; k < sens.size(); ++k) eq.changeLayout(form, serialData(yS[k]), serialData(ypS[k]));
    if (form == DynamicForm::Ggl) {
      std::vector<double*> sv(sens.size());
      for (size_t k = 0; k < sens.size(); ++k) sv[k] = serialData(yS[k]);
      eq.projectDynamicState(data, t, data.damping, serialData(y), static_cast<int>(sv.size()), sv.data());
      std::copy_n(serialData(y) + eq.nq(), eq.nq(), serialData(yp));  // q' = v
      for (size_t k = 0; k < sens.size(); ++k) std::copy_n(sv[k] + eq.nq(), eq.nq(), serialData(ypS[k]));
    }
    if (form == DynamicForm::Damped) {
      // delta: 1e-10 of the largest diagonal of Phi_q M^-1 Phi_q^T, so that
      // the multipliers change by 1e-10 of themselves where Phi_q is regular;
      // w: the drift's time constant a tenth of the span.
      data.damping = kDampingFraction * eq.constraintCompliance(data, serialData(y));
      data.baumgarte = 10.0 / (times.back() - times.front());
    }
    useForm(form);
    check(IDAReInit(ida, t, y, yp), "IDAReInit");
    check(IDASetInitStep(ida, std::abs(h)), "IDASetInitStep");
    check(IDASetMinStep(ida, floored ? min_step : 1e-6 * min_step), "IDASetMinStep");
    check(IDASetStopTime(ida, next_stop), "IDASetStopTime");
    if (!sens.empty()) {
      check(IDASensReInit(ida, IDA_STAGGERED, yS, ypS), "IDASensReInit");
      check(IDASetSensErrCon(ida, SUNTRUE), "IDASetSensErrCon");
    }
  }
  /// A passage begins at t: its record, the rows nearly dependent named.
  void beginPassage(SimulationSummary& sum, double t) {
    SimulationSummary::SingularPassage p;
    p.t_enter = p.t_leave = t;
    p.smallest = monitor.smallest();
    for (int r : monitor.nearlyDependentRows()) p.rows.push_back(model.constraintName(eq.constraints().modelRow(r)));
    sum.passages.push_back(std::move(p));
  }
  static constexpr double kDampingFraction = 1e-10;
  // The smallest singular value of the row-normalised Phi_q (dof.hpp) at
  // which the damped form takes over, and at which GGL resumes.
  static constexpr double kEnterDamped = 1e-3, kLeaveDamped = 1e-2;
  // and below which a failure of the GGL corrector is taken for its singularity
  static constexpr double kFailedNear = 0.1;
  // Constraint violation, in tolerances, at which the damped form gives up.
  static constexpr double kLostConstraint = 1e4;

  void run(std::span<const double> p, SimulationResult& r) {
    const auto start = std::chrono::steady_clock::now();
    if (static_cast<int>(p.size()) != model.np())
      throw std::invalid_argument("expected " + std::to_string(model.np()) + " parameter values, got " +
                                  std::to_string(p.size()));
    r.sens = sens;
    r.summary = SimulationSummary();
    auto& sum = r.summary;
    sum.analysis = eq.analysis();
    const auto nt = static_cast<Eigen::Index>(times.size());
    const int nq = eq.nq();
    r.t.resize(nt);
    r.q.resize(sampler.outputsOnly() ? 0 : nt, nq);
    r.v.resize(sampler.outputsOnly() ? 0 : nt, nq);
    r.points.resize(nt, sampler.pointColumns());
    if (eq.analysis() == Analysis::Dynamic) r.lambda.resize(nt, eq.nc());
    r.dq.resize(opt.body_sensitivities ? sens.size() : 0);
    r.dpoints.resize(sens.size());
    for (auto& m : r.dq) m.resize(nt, nq);
    for (auto& m : r.dpoints) m.resize(nt, r.points.cols());

    auto finish = [&](Eigen::Index rows) {
      r.t.conservativeResize(rows);
      if (!sampler.outputsOnly()) r.q.conservativeResize(rows, Eigen::NoChange), r.v.conservativeResize(rows, Eigen::NoChange);
      r.points.conservativeResize(rows, Eigen::NoChange);
      if (eq.analysis() == Analysis::Dynamic) r.lambda.conservativeResize(rows, Eigen::NoChange);
      for (auto& m : r.dq) m.conservativeResize(rows, Eigen::NoChange);
      for (auto& m : r.dpoints) m.conservativeResize(rows, Eigen::NoChange);
      for (int d = 0; d < static_cast<int>(geo.value.driver_offset.size()); ++d)
        sum.driver_positions.push_back(eq.constraints().driverPosition(geo.value, d, sum.t_end)),
            sum.driver_slides.push_back(model.drivers()[static_cast<size_t>(d)].kind == Driver::Kind::Slide);
      sum.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    };

    sum.t_end = times.front();
    for (size_t k = 0; k < p.size(); ++k)
      if (!std::isfinite(p[k])) {
        geo = Geometry();  // no driver angles from a set that has none
        sum.reason = StopReason::NonFiniteParameter;
        sum.cause = "parameter '" + model.parameters()[k].name + "' is " + (std::isnan(p[k]) ? "NaN" : "infinite") +
                    ", not a finite number";
        sum.ida_flag = "none";
        finish(0);
        return;
      }
    geo = computeGeometry(model, p, sens);
    if (!geo.value.degenerate.empty()) {
      sum.reason = StopReason::DegenerateGeometry;
      sum.cause = "degenerate geometry: " + geo.value.degenerate;
      sum.ida_flag = "none";
      finish(0);
      return;
    }
    data.setGeometry(&geo);
    // A start at a singular configuration: rank loss of Phi_q(q0), judged row
    // by row relative to each row's size (scale-free).
    const DofReport rank0 = monitor.startRank(geo);
    if (!rank0.redundant.empty()) {
      sum.reason = StopReason::SingularAtStart;
      sum.cause = "singular configuration at the start: Phi_q loses rank (" + model.constraintName(eq.constraints().modelRow(rank0.redundant[0])) + ")";
      sum.ida_flag = "none";
      finish(0);
      return;
    }
    if (data.form != DynamicForm::Ggl) useForm(DynamicForm::Ggl);  // the last run ended damped
    eq.initialValues(data, model, p, times.front(), start_y, start_yp, start_s, start_sp, start_ypp);
    monitor.start(geo, times.front(), times.back(), start_y.data());
    sum.singularity_measure = 1.0;
    const auto n = static_cast<Eigen::Index>(eq.size());
    Eigen::Map<Eigen::VectorXd>(serialData(y), n) = start_y;
    Eigen::Map<Eigen::VectorXd>(serialData(yp), n) = start_yp;
    check(IDAReInit(ida, times.front(), y, yp), "IDAReInit");
    check(IDASetInitStep(ida, firstStep(start_y, start_ypp)), "IDASetInitStep");
    // A start close to (not at) a dead centre may need first steps far below
    // the floor; the start is assembled and of full rank, so nothing is
    // crawled towards there.
    check(IDASetMinStep(ida, 1e-6 * min_step), "IDASetMinStep");
    bool floored = false;
    if (!sens.empty()) {
      for (size_t k = 0; k < sens.size(); ++k) {
        Eigen::Map<Eigen::VectorXd>(serialData(yS[k]), n) = start_s[k];
        Eigen::Map<Eigen::VectorXd>(serialData(ypS[k]), n) = start_sp[k];
      }
      check(IDASensReInit(ida, IDA_STAGGERED, yS, ypS), "IDASensReInit");
      check(IDASetSensErrCon(ida, SUNTRUE), "IDASetSensErrCon");  // IDASensReInit may leave it off
    }
    const bool to_outputs = opt.step_to_outputs && nt > 1;
    check(IDASetStopTime(ida, to_outputs ? times[1] : times.back()), "IDASetStopTime");
    error = nullptr;
    ida_message.clear();

    history.reset(static_cast<int>(n));
    history.push(times.front(), start_y.data());  // also the state a failure in the first step reports on
    // First sample: the initial state itself.
    Eigen::Index row = 0;
    std::vector<const double*> sptr(sens.size());
    for (size_t k = 0; k < sens.size(); ++k) sptr[k] = start_s[k].data();
    sampler.start(geo, times.front(), start_s, start_sp);
    sampler.record(r, row++, times.front(), start_y.data(), start_yp.data(), sptr);

    double tret = times.front();
    int flag = IDA_SUCCESS;
    const bool dynamic = eq.analysis() == Analysis::Dynamic;
    double damped_since = 0.0;
    auto nextStop = [&] { return to_outputs ? times[static_cast<size_t>(row)] : times.back(); };
    while (row < nt) {
      flag = IDASolve(ida, times.back(), &tret, ytmp, yp, IDA_ONE_STEP);
      if (error) std::rethrow_exception(error);
      if (flag < 0) {
          // Dynamic analysis, close to a singular configuration: the GGL form's
        // corrector failed there; go on from the last step in the damped form.
        if (dynamic && data.form == DynamicForm::Ggl && history.newestTime() > times.front() &&
            (monitor.afresh(history.newestTime(), history.newest(), LS, A), monitor.smallest() < kFailedNear)) {
          switchForm(DynamicForm::Damped, history.newestTime(), sum, floored, nextStop());
          beginPassage(sum, history.newestTime());
          damped_since = history.newestTime();
          continue;
        }
        break;
      }
      history.push(tret, serialData(ytmp));  // y(tret): the last successful step
      if (!floored) {
        double h = 0;
        check(IDAGetLastStep(ida, &h), "IDAGetLastStep");
        if (std::abs(h) >= min_step) check(IDASetMinStep(ida, min_step), "IDASetMinStep"), floored = true;
      }
      // Outputs passed by this step, interpolated from IDAS's history.
      if (!sens.empty()) loadSensitivityEnd(tret);
      if (row < nt && times[static_cast<size_t>(row)] <= tret * (1 + 1e-15)) {
        int order = 0;
        IDAGetLastOrder(ida, &order);
        sampler.loadStep(tret, order, history);
        row = sampler.recordStep(r, row, tret);
      }
      sum.t_end = tret;
      sum.singularity_measure = monitor.afterStep(history.newestTime(), history.newest(), LS, A);
      if (dynamic) {
        // A free motion carries itself through an isolated singular
        // configuration: there the damped form, back to GGL once past it.
        const double sigma = monitor.smallest();
        if (data.form == DynamicForm::Ggl && sigma < kEnterDamped) {
          switchForm(DynamicForm::Damped, tret, sum, floored, nextStop());
          beginPassage(sum, tret);
          damped_since = tret;
        } else if (data.form == DynamicForm::Damped) {
          // A motion that cannot go on (a driver pushing into a dead centre,
          // an assembly lost) leaves its constraints: a true stop.
          const auto [row_violated, ratio] =
              eq.worstConstraintViolation(data, tret, history.newest(), opt.atol, model.lengthScale());
          if (ratio > kLostConstraint) {
            std::ostringstream os;
            os << "singular configuration the motion cannot pass: in the damped form from t = " << damped_since
               << " s, constraint " << model.constraintName(row_violated) << " is violated by " << ratio
               << " times its tolerance";
            sum.reason = StopReason::SingularConfiguration;
            sum.cause = os.str();
            break;
          }
          if (sigma > kLeaveDamped) {
            switchForm(DynamicForm::Ggl, tret, sum, floored, nextStop());
            sum.passages.back().t_leave = tret;
          }
        }
      } else if (sum.singularity_measure < opt.singular_threshold) {
        flag = IDA_SUCCESS;
        sum.reason = StopReason::SingularConfiguration;
        sum.cause = monitor.stopCause(sum.singularity_measure);
        break;
      }
      if (monitor.foldAhead(tret, history, sum)) break;
      if (flag == IDA_TSTOP_RETURN) {
        if (!to_outputs || row >= nt) break;
        check(IDASetStopTime(ida, times[static_cast<size_t>(row)]), "IDASetStopTime");  // the next output
      }
    }
    fillCounters(sum);
    if (data.form == DynamicForm::Damped && !sum.passages.empty()) sum.passages.back().t_leave = sum.t_end;
    sum.ida_flag = flagName(flag);
    if (flag < 0) {
      sum.singularity_measure = monitor.afresh(history.newestTime(), history.newest(), LS, A);
      // Close to a dead centre the solution's rates grow without bound and IDAS
      // fails just before the threshold is reached: say so.
      const bool singular = sum.singularity_measure < 0.1;
      sum.reason = singular ? StopReason::SingularConfiguration : StopReason::IntegratorFailure;
      sum.cause = singular
                      ? SingularityMonitor::singularCause(sum.singularity_measure)
                      : std::string("integrator failure: ") + ida_message;
    } else if (row < nt && sum.reason == StopReason::None) {
      sum.reason = StopReason::StoppedEarly;
      sum.cause = "stopped before the last output time";
    }
    finish(row);
  }

  double min_step = 0;  ///< the floor of the step size [s]

  /// The first step: opt.initial_step if set; otherwise (kinematic analysis)
  /// the step whose first-order error h^2/2 |y''| is a fixed fraction of the
  /// tolerance, in IDAS's weights 1 / (rtol |y| + atol). A fixed small step
  /// spends steps growing (by at most 4x each) for no smaller error; near a
  /// dead centre, where y'' is large, this starts smaller.
  double firstStep(const Eigen::VectorXd& y_0, const Eigen::VectorXd& ypp_0) const {
    if (opt.initial_step > 0.0) return opt.initial_step;
    if (ypp_0.size() == 0) return 1e-5;
    double sum = 0.0;
    for (Eigen::Index i = 0; i < y_0.size(); ++i) {
      const double w = ypp_0(i) / (opt.rtol * std::abs(y_0(i)) + atol_y(i));
      sum += w * w;
    }
    const double norm = std::sqrt(sum / static_cast<double>(y_0.size()));
    const double span = times.back() - times.front();
    // Half the step at which the first-order error equals the tolerance:
    // fewest steps on the reference four-bar from 1e-5 to 3e-9 (0.1 to 1 tried).
    const double h = norm > 0.0 ? 0.5 * std::sqrt(2.0 / norm) : 0.01 * span;
    return std::clamp(h, 1e-6 * min_step, 0.01 * span);
  }
};


const char* stopReasonName(StopReason r) {
  switch (r) {
    case StopReason::None: return "none";
    case StopReason::NonFiniteParameter: return "non-finite parameter";
    case StopReason::DegenerateGeometry: return "degenerate geometry";
    case StopReason::SingularAtStart: return "singular at the start";
    case StopReason::SingularConfiguration: return "dead centre or lost assembly";
    case StopReason::IntegratorFailure: return "integrator failure";
    case StopReason::StoppedEarly: return "stopped early";
  }
  return "?";
}

std::string sundialsVersion() {
  char v[64] = {0};
  SUNDIALSGetVersion(v, sizeof v);
  return v;
}

Simulator::Simulator(const Model& model, SimulatorOptions options)
    : impl_(std::make_unique<Impl>(model, std::move(options))) {}
Simulator::~Simulator() = default;
SimulationResult Simulator::run(std::span<const double> p) {
  SimulationResult r;
  impl_->run(p, r);
  return r;
}
void Simulator::run(std::span<const double> p, SimulationResult& out) { impl_->run(p, out); }

void Simulator::setOutputTimes(const std::vector<double>& times) {
  auto& now = impl_->times;
  if (times.size() < 2 || times.front() != now.front() || times.back() != now.back())
    throw std::invalid_argument("output times: the first and the last must stay those the simulator was made with");
  for (size_t k = 1; k < times.size(); ++k)
    if (!(times[k] > times[k - 1])) throw std::invalid_argument("output times must increase strictly");
  now = times;  // the sampler reads them by reference, every run
  impl_->checkRecordingBudget();
}
const Model& Simulator::model() const { return impl_->model; }
const SimulatorOptions& Simulator::options() const { return impl_->opt; }

}  // namespace mechsynth::multibody
