// IDAS glue: memory, tolerances, the linear solver and the callbacks, kept
// in this one file behind RAII. Callbacks never let an exception cross into
// C: they store it and return -1.
#include "multibody/integrator/simulator.hpp"

#include <algorithm>
#include <array>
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

#include "multibody/integrator/condition_estimate.hpp"
#include "multibody/integrator/dense_linear_solver.hpp"
#include "multibody/dae/dof.hpp"
#include "multibody/dae/equations.hpp"
#include "multibody/integrator/fast_nvector.hpp"
#include "multibody/dae/fold.hpp"
#include "multibody/integrator/fresh_newton.hpp"
#include "multibody/integrator/idas_session.hpp"
#include "multibody/integrator/sample_batch.hpp"
#include "multibody/integrator/singularity_monitor.hpp"
#include "multibody/integrator/step_history.hpp"
#include "multibody/integrator/rotation_near.hpp"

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
  auto fail = [&](const char* msg) {
    if (why) *why = msg;
    return false;
  };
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
  switch (termination) {
    case Termination::Success: os << "completed"; break;
    case Termination::Singular: os << "SINGULAR"; break;
    case Termination::Failure: os << "FAILED"; break;
  }
  os << " at t = " << t_end << " s";
  if (!driver_angles.empty()) {
    os << " (driver angle";
    for (double a : driver_angles) os << ' ' << a * 180.0 / M_PI;
    os << " deg)";
  }
  if (!cause.empty()) os << ": " << cause;
  os << "; singularity measure " << singularity_measure << " (1 at the start); " << ida_flag << ", " << steps << " steps, " << residual_evals << " residuals, " << jacobian_evals
     << " Jacobians, " << newton_iterations << " Newton iterations, " << newton_failures << " Newton failures, "
     << error_test_failures << " error-test failures, order " << last_order;
  if (sens_newton_iterations) os << ", " << sens_newton_iterations << " sensitivity Newton iterations";
  os << ", " << wall_s * 1e6 << " us";
  return os.str();
}

struct Simulator::Impl {
  const Model& model;
  SimulatorOptions opt;
  Equations eq;
  std::vector<int> sens;
  std::vector<double> times;
  bool sparse = false;  // KLU, for models of more than 60 unknowns unless told
  EquationsData data;   // the equations' state in this run
  SingularityMonitor monitor;
  Geometry geo;
  std::vector<std::pair<int, int>> output_attachment;  // (moving body or -1, attachment)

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
  // Sparse pattern: slot of each Jacobian entry in emission order, and the CSC arrays.
  std::vector<int> slot;
  std::vector<sunindextype> colptr, rowval;

  Impl(const Model& m, const SimulatorOptions& o)
      : model(m),
        opt(o.resolved(m)),
        eq(m, opt.eliminate_prescribed),
        sparse(opt.linear_solver == LinearSolverKind::Sparse ||
               (opt.linear_solver == LinearSolverKind::Auto && eq.size() > 60)),
        data(eq.nq(), eq.nc()),
        monitor(eq, data, opt, sparse) {
    std::string why;
    if (!opt.isValid(&why)) throw std::invalid_argument("simulator options: " + why);
    if (opt.sensitivities) {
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
    }
    times = opt.times;
    if (times.empty()) {
      const auto& sp = m.span();
      for (int k = 0; k < sp.samples; ++k)
        times.push_back(sp.t0 + (sp.t1 - sp.t0) * k / (sp.samples - 1));
    }
    if (times.size() < 2) throw std::invalid_argument("simulator options: need at least two output times");
    checkRecordingBudget();
    for (auto p : m.outputs()) {
      for (size_t b = 1; b < m.bodies().size(); ++b) {
        const int a = m.attachment(BodyIndex(static_cast<int>(b)), p);
        if (a >= 0) {
          output_attachment.emplace_back(static_cast<int>(b) - 1, a);
          break;
        }
      }
    }
    create();  // what it made before a failure is freed with the session
  }

  /// What a run records is held in memory: refuse up front, with the sizes,
  /// a run that would hold more than kRecordingBudget (samples 10,000,000
  /// with three outputs or with sensitivities used to end in bad_alloc).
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
    if (flag < 0) throw std::runtime_error(std::string("IDAS: ") + what + " failed: " + flagName(flag));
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

  static int jacDense(realtype t, realtype cj, N_Vector y, N_Vector, N_Vector, SUNMatrix J, void* user, N_Vector,
                      N_Vector, N_Vector) {
    auto& s = self(user);
    try {
      double* data = SM_DATA_D(J);
      const sunindextype ld = SM_ROWS_D(J);
      s.eq.forEachJacobian(s.data, t, serialData(y), cj, [&](int r, int c, double v) { data[c * ld + r] += v; });
      return 0;
    } catch (...) {
      s.error = std::current_exception();
      return -1;
    }
  }

  static int jacSparse(realtype t, realtype cj, N_Vector y, N_Vector, N_Vector, SUNMatrix J, void* user, N_Vector,
                       N_Vector, N_Vector) {
    auto& s = self(user);
    try {
      // IDAS zeroes the whole matrix, index arrays included: rewrite the pattern.
      std::copy(s.colptr.begin(), s.colptr.end(), SM_INDEXPTRS_S(J));
      std::copy(s.rowval.begin(), s.rowval.end(), SM_INDEXVALS_S(J));
      double* data = SM_DATA_S(J);
      size_t k = 0;
      s.eq.forEachJacobian(s.data, t, serialData(y), cj, [&](int, int, double v) { data[s.slot[k++]] += v; });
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

  void buildSparsePattern() {
    // The structure does not depend on values: emit once at the nominal geometry.
    std::vector<std::pair<int, int>> entries;
    Eigen::VectorXd y0 = Eigen::VectorXd::Zero(eq.size());
    const std::vector<double> p0 = model.nominal();
    Geometry g = computeGeometry(model, p0, {});
    data.setGeometry(&g);
    eq.forEachJacobian(data, 0.0, y0.data(), 1.0, [&](int r, int c, double) { entries.emplace_back(c, r); });
    data.setGeometry(nullptr);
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
    Dn.resize(n, StepHistory::kMaxOrder + 1);
    ys.resize(n);
    yds.resize(n);
    ss.assign(sens.size(), Eigen::VectorXd::Zero(n));
    for (auto* M : {&S0, &Sd0, &S1, &Sd1}) M->setZero(n, static_cast<Eigen::Index>(sens.size()));
    outputs_only = !opt.record_bodies && eq.analysis() == Analysis::Kinematic;
    // Where each output body's coordinates are in y (-1: a prescribed body's).
    const PrescribedMotion& pm = eq.prescribed();
    output_row.clear();
    for (const auto& [b, a] : output_attachment)
      output_row.push_back(pm.empty() ? 3 * b : pm.reducedCoordinate()[static_cast<size_t>(3 * b)]);
    samples_in_full = !pm.empty() && (!outputs_only || opt.body_sensitivities ||
                                      std::find(output_row.begin(), output_row.end(), -1) != output_row.end());
    if (samples_in_full) {
      q_full.resize(eq.nq()), qdot_full.resize(eq.nq());
      s_full.assign(sens.size(), Eigen::VectorXd::Zero(eq.nq()));
    }
    std::vector<int> output_rows;  // the rows of y that the output points need
    for (const int o : output_row)
      for (int c = 0; o >= 0 && c < 3; ++c)
        if (std::find(output_rows.begin(), output_rows.end(), o + c) == output_rows.end()) output_rows.push_back(o + c);
    const int body_rows = std::min(eq.nq(), static_cast<int>(n));  // q in y: all of y for kinematic analysis
    for (int r = 0; r < static_cast<int>(n); ++r) interp_rows.push_back(r);
    if (outputs_only && !samples_in_full) interp_rows = output_rows;
    for (int r = 0; r < body_rows; ++r) sens_rows.push_back(r);
    if (!opt.body_sensitivities && !samples_in_full) sens_rows = output_rows;
    batch_outputs = outputs_only && !samples_in_full;
    sens_slot.assign(static_cast<size_t>(n), -1);
    for (size_t i = 0; i < sens_rows.size(); ++i) sens_slot[static_cast<size_t>(sens_rows[i])] = static_cast<int>(i);
    for (auto* v : {&b_dt, &b_u, &b_c, &b_s, &b_ax, &b_ay, &b_y[0], &b_y[1], &b_y[2]}) v->assign(times.size(), 0.0);
    if (sparse) {
      buildSparsePattern();
      A = SUNSparseMatrix(n, n, static_cast<sunindextype>(rowval.size()), CSC_MAT, ctx);
      LS = SUNLinSol_KLU(y, A, ctx);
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
      // dp_k = 0.01 max(|p_k|, range width). (Over the whole scale the angles'
      // sensitivities of the reference four-bar got 10x smaller errors for
      // 50 % more time, and a start near a dead centre failed below 1e-9.)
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

  // IDAS's interpolant over the last step in Newton's form about its end tn
  // (step_history.hpp): loaded once per step instead of evaluated through
  // IDAS once or twice per output instant.
  Eigen::MatrixXd Dn;                // (n x order+1) Newton coefficients d_j
  StepHistory::Nodes interp_z{};     // its nodes t_{n-j} - tn
  int interp_order = 0;
  double interp_tn = 0.0;
  Eigen::VectorXd ys, yds;           // y and y' at an output instant
  Eigen::VectorXd start_y, start_yp, start_ypp;  // the run's initial values (members: buffers reused)
  std::vector<Eigen::VectorXd> start_s, start_sp;
  std::vector<Eigen::VectorXd> ss;   // sensitivities at an output instant

  // Sensitivities between step ends by cubic Hermite interpolation of s and
  // s' at both ends, which the corrector leaves (loadSensitivityEnd): no
  // IDAS interpolation at all, the cost that dominated with 6 parameters. The
  // step sizes IDAS picks for its order-k error test keep the interpolation
  // error far below it.
  Eigen::MatrixXd S0, Sd0, S1, Sd1;  // (n x ns) s and s' at the previous and last step end
  double ts0 = 0.0, ts1 = 0.0;
  std::vector<int> sens_rows;        // components of s that outputs need
  std::vector<int> interp_rows;      // components of y interpolated at outputs (all, unless bodies are not recorded)
  bool outputs_only = false;         // kinematic analysis without recording the bodies

  /// s and s' at the step's end tn as the staggered corrector left them:
  /// s_n, and s'_n = s'_pred + cj (s_n - s_pred), the BDF formula IDAS's
  /// final update applies (its own s' vectors may be scratch by now).
  void loadSensitivityEnd(double tn) {
    std::swap(S0, S1);
    std::swap(Sd0, Sd1);
    ts0 = ts1;
    ts1 = tn;
    const auto n = static_cast<Eigen::Index>(eq.size());
    double t_n = 0.0, cj = 0.0;
    N_Vector *s_pred = nullptr, *sp_pred = nullptr, *s_n = nullptr, *sp_n = nullptr;
    void* user = nullptr;
    check(IDAGetNonlinearSystemDataSens(ida, &t_n, &s_pred, &sp_pred, &s_n, &sp_n, &cj, &user),
          "IDAGetNonlinearSystemDataSens");
    for (size_t i = 0; i < sens.size(); ++i) {
      const auto k = static_cast<Eigen::Index>(i);
      using Map = Eigen::Map<const Eigen::VectorXd>;
      const Map s(serialData(s_n[i]), n), s0(serialData(s_pred[i]), n);
      S1.col(k) = s;
      Sd1.col(k) = Map(serialData(sp_pred[i]), n) + cj * (s - s0);
    }
  }

  /// The Hermite cubic of each needed component as a polynomial in
  /// u = (t - ts0) / h, once per step: s = ((c3 u + c2) u + c1) u + c0.
  std::vector<double> sens_poly;  // (ns x sens_rows x 4)
  void loadSensitivityPolynomials() {
    const double h = ts1 - ts0;
    const size_t nr = sens_rows.size();
    sens_poly.resize(sens.size() * nr * 4);
    double* c = sens_poly.data();
    for (size_t i = 0; i < sens.size(); ++i) {
      const auto k = static_cast<Eigen::Index>(i);
      for (const int r : sens_rows) {
        const double s0 = S0(r, k), d0 = h * Sd0(r, k), s1 = S1(r, k), d1 = h * Sd1(r, k);
        c[0] = s0;
        c[1] = d0;
        c[2] = 3 * (s1 - s0) - 2 * d0 - d1;
        c[3] = 2 * (s0 - s1) + d0 + d1;
        c += 4;
      }
    }
  }

  void evalSensitivities(double t) {
    const double h = ts1 - ts0, u = h > 0.0 ? (t - ts0) / h : 1.0;
    const double* c = sens_poly.data();
    for (size_t i = 0; i < sens.size(); ++i) {
      double* out = ss[i].data();
      for (const int r : sens_rows) {
        out[r] = ((c[3] * u + c[2]) * u + c[1]) * u + c[0];
        c += 4;
      }
    }
  }

  /// The interpolant through the last step ends (step_history.hpp). IDAS's
  /// y' at tn is the BDF formula's, not this interpolant's derivative (with
  /// it, E was 3x farther from the closed form).
  StepHistory history;
  void loadInterpolant(double tn) {
    IDAGetLastOrder(ida, &interp_order);
    interp_tn = tn;
    history.newton(interp_order, interp_rows, Dn, interp_z);
  }

  /// Each output body's rotation, near the last sample's (see rotation_near.hpp).
  std::vector<RotationNear> output_rotation;

  void evalInterpolant(double t) {
    const double dt = t - interp_tn;
    const int ld = static_cast<int>(Dn.rows());
    for (const int r : interp_rows) {
      ys(r) = StepHistory::value(&Dn(r, 0), ld, interp_z, interp_order, dt);
      if (!outputs_only) yds(r) = StepHistory::derivative(&Dn(r, 0), ld, interp_z, interp_order, dt);  // rates recorded
    }
  }

  /// The samples one step passed, on the common path (kinematic analysis,
  /// output points of integrated bodies only): each quantity for all of them
  /// in one loop, written into the result's columns, which run along time.
  bool batch_outputs = false;
  std::vector<int> sens_slot;  // row of y -> its place in sens_rows (-1: not interpolated)
  std::vector<double> b_dt, b_u, b_c, b_s, b_ax, b_ay;  // (samples) scratch
  std::array<std::vector<double>, 3> b_y;                // x, y, phi of a body at the samples
  void recordBatch(SimulationResult& r, Eigen::Index first, int m, double tret) {
    if (m <= 0) return;
    const double* t = times.data() + first;
    const double h = ts1 - ts0;
    for (int j = 0; j < m; ++j) {
      const double tj = std::min(t[j], tret);
      b_dt[static_cast<size_t>(j)] = tj - interp_tn;
      b_u[static_cast<size_t>(j)] = h > 0.0 ? (tj - ts0) / h : 1.0;
    }
    r.t.segment(first, m) = Eigen::Map<const Eigen::VectorXd>(t, m);
    const size_t nr = sens_rows.size();
    const int ld = static_cast<int>(Dn.rows());
    for (size_t o = 0; o < output_attachment.size(); ++o) {
      const int a = output_attachment[o].second, b3 = output_row[o];
      for (int c = 0; c < 3; ++c)
        batch::newton(m, b_dt.data(), &Dn(b3 + c, 0), ld, interp_z.data(), interp_order, b_y[c].data());
      output_rotation[o].at(b_y[2].data(), m, b_c.data(), b_s.data());
      const auto& s = geo.value.s[static_cast<size_t>(a)];
      const auto col = 2 * static_cast<Eigen::Index>(o);
      batch::point(m, b_y[0].data(), b_y[1].data(), b_c.data(), b_s.data(), s.x(), s.y(), b_ax.data(), b_ay.data(),
                   &r.points(first, col), &r.points(first, col + 1));
      for (size_t k = 0; k < sens.size(); ++k) {
        auto poly = [&](int yrow) {
          return sens_poly.data() + (k * nr + static_cast<size_t>(sens_slot[static_cast<size_t>(yrow)])) * 4;
        };
        const auto kk = static_cast<Eigen::Index>(k);
        batch::pointSensitivity(m, b_u.data(), poly(b3), poly(b3 + 1), poly(b3 + 2), b_c.data(), b_s.data(),
                                b_ax.data(), b_ay.data(), geo.s_p(2 * a, kk), geo.s_p(2 * a + 1, kk),
                                &r.dpoints[k](first, col), &r.dpoints[k](first, col + 1));
      }
    }
  }

  std::vector<int> output_row;   // offset of each output body's coordinates in y, -1 if prescribed
  bool samples_in_full = false;  // the samples need the prescribed bodies too
  Eigen::VectorXd q_full, qdot_full;
  std::vector<Eigen::VectorXd> s_full;
  std::vector<const double*> s_full_ptr;

  /// Stores output row `row` from y (n), y' (kinematic) and the sensitivities (ns x n).
  void recordSample(SimulationResult& r, Eigen::Index row, double t, const double* yv, const double* qdot,
                    const std::vector<const double*>& sv_in) {
    const int nq = eq.nq();
    const std::vector<const double*>* sv_ptr = &sv_in;
    if (samples_in_full) {  // all bodies' coordinates, the prescribed ones in closed form
      eq.fullCoordinates(data, t, yv, q_full.data());
      if (!outputs_only) eq.fullRates(data, t, yv, qdot, qdot_full.data());
      s_full_ptr.resize(sv_in.size());
      for (size_t k = 0; k < sv_in.size(); ++k) {
        eq.fullSensitivity(data, t, yv, static_cast<int>(k), sv_in[k], s_full[k].data());
        s_full_ptr[k] = s_full[k].data();
      }
      yv = q_full.data(), qdot = qdot_full.data(), sv_ptr = &s_full_ptr;
    }
    const auto& sv_all = *sv_ptr;
    r.t(row) = t;
    if (eq.analysis() == Analysis::Dynamic) {
      r.q.row(row) = Eigen::Map<const Eigen::VectorXd>(yv, nq).transpose();
      r.v.row(row) = Eigen::Map<const Eigen::VectorXd>(yv + nq, nq).transpose();
      r.lambda.row(row) = Eigen::Map<const Eigen::VectorXd>(yv + 2 * nq, eq.nc()).transpose();
    } else if (!outputs_only) {
      r.q.row(row) = Eigen::Map<const Eigen::VectorXd>(yv, nq).transpose();
      r.v.row(row) = Eigen::Map<const Eigen::VectorXd>(qdot, nq).transpose();
    }
    for (size_t o = 0; o < output_attachment.size(); ++o) {
      const auto [body, a] = output_attachment[o];
      const int b3 = samples_in_full ? 3 * body : output_row[o];  // the body's x, y, phi
      const auto& s = geo.value.s[static_cast<size_t>(a)];
      double c, sn;
      output_rotation[o].at(yv[b3 + 2], c, sn);
      const double ax = c * s.x() - sn * s.y(), ay = sn * s.x() + c * s.y();
      const auto col = 2 * static_cast<Eigen::Index>(o);
      r.points(row, col) = yv[b3] + ax;
      r.points(row, col + 1) = yv[b3 + 1] + ay;
      for (size_t k = 0; k < sv_all.size(); ++k) {
        // d(r + A s)/dp = dr + perp(A s) dphi + A ds
        const double* sv = sv_all[k];
        const double dsx = geo.s_p(2 * a, static_cast<Eigen::Index>(k));
        const double dsy = geo.s_p(2 * a + 1, static_cast<Eigen::Index>(k));
        const double dphi = sv[b3 + 2];
        r.dpoints[k](row, col) = sv[b3] - ay * dphi + c * dsx - sn * dsy;
        r.dpoints[k](row, col + 1) = sv[b3 + 1] + ax * dphi + sn * dsx + c * dsy;
      }
    }
    if (opt.body_sensitivities)
      for (size_t k = 0; k < sv_all.size(); ++k)
        r.dq[k].row(row) = Eigen::Map<const Eigen::VectorXd>(sv_all[k], nq).transpose();
  }

  void fillCounters(SimulationSummary& s) {
    s.rtol = opt.rtol;
    s.atol_length = opt.atol;
    s.atol_angle = opt.atol / model.lengthScale();
    long v = 0;
    IDAGetNumSteps(ida, &v), s.steps = v;
    IDAGetNumResEvals(ida, &v), s.residual_evals = v;
    IDAGetNumJacEvals(ida, &v), s.jacobian_evals = v;
    IDAGetNumLinSolvSetups(ida, &v), s.linear_setups = v;
    IDAGetNumNonlinSolvIters(ida, &v), s.newton_iterations = v;
    IDAGetNumNonlinSolvConvFails(ida, &v), s.newton_failures = v;
    IDAGetNumErrTestFails(ida, &v), s.error_test_failures = v;
    int k = 0;
    IDAGetLastOrder(ida, &k), s.last_order = k;
    if (!sens.empty()) {
      IDAGetSensNumNonlinSolvIters(ida, &v), s.sens_newton_iterations = v;
      IDAGetSensNumResEvals(ida, &v), s.sens_residual_evals = v;
    }
  }

  void run(std::span<const double> p, SimulationResult& r) {
    const auto start = std::chrono::steady_clock::now();
    if (static_cast<int>(p.size()) != model.np())
      throw std::invalid_argument("expected " + std::to_string(model.np()) + " parameter values, got " +
                                  std::to_string(p.size()));
    r.sens = sens;
    r.summary = SimulationSummary();
    output_rotation.assign(output_attachment.size(), RotationNear());  // nothing from the run before
    auto& sum = r.summary;
    sum.analysis = eq.analysis();
    const auto nt = static_cast<Eigen::Index>(times.size());
    const int nq = eq.nq();
    r.t.resize(nt);
    r.q.resize(outputs_only ? 0 : nt, nq);
    r.v.resize(outputs_only ? 0 : nt, nq);
    r.points.resize(nt, 2 * static_cast<Eigen::Index>(output_attachment.size()));
    if (eq.analysis() == Analysis::Dynamic) r.lambda.resize(nt, eq.nc());
    r.dq.resize(opt.body_sensitivities ? sens.size() : 0);
    r.dpoints.resize(sens.size());
    for (auto& m : r.dq) m.resize(nt, nq);
    for (auto& m : r.dpoints) m.resize(nt, r.points.cols());

    auto finish = [&](Eigen::Index rows) {
      r.t.conservativeResize(rows);
      if (!outputs_only) r.q.conservativeResize(rows, Eigen::NoChange), r.v.conservativeResize(rows, Eigen::NoChange);
      r.points.conservativeResize(rows, Eigen::NoChange);
      if (eq.analysis() == Analysis::Dynamic) r.lambda.conservativeResize(rows, Eigen::NoChange);
      for (auto& m : r.dq) m.conservativeResize(rows, Eigen::NoChange);
      for (auto& m : r.dpoints) m.conservativeResize(rows, Eigen::NoChange);
      for (int d = 0; d < static_cast<int>(geo.value.driver_offset.size()); ++d)
        sum.driver_angles.push_back(eq.constraints().driverAngle(geo.value, d, sum.t_end));
      sum.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    };

    sum.t_end = times.front();
    for (size_t k = 0; k < p.size(); ++k)
      if (!std::isfinite(p[k])) {
        geo = Geometry();  // no driver angles from a set that has none
        sum.termination = Termination::Failure;
        sum.reason = StopReason::NonFiniteParameter;
        sum.cause = "parameter '" + model.parameters()[k].name + "' is " + (std::isnan(p[k]) ? "NaN" : "infinite") +
                    ", not a finite number";
        sum.ida_flag = "none";
        finish(0);
        return;
      }
    geo = computeGeometry(model, p, sens);
    if (!geo.value.degenerate.empty()) {
      sum.termination = Termination::Singular;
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
      sum.termination = Termination::Singular;
      sum.reason = StopReason::SingularAtStart;
      sum.cause = "singular configuration at the start: Phi_q loses rank (" + model.constraintName(rank0.redundant[0]) + ")";
      sum.ida_flag = "none";
      finish(0);
      return;
    }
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
    check(IDASetStopTime(ida, times.back()), "IDASetStopTime");
    error = nullptr;
    ida_message.clear();

    history.reset(static_cast<int>(n));
    history.push(times.front(), start_y.data());  // also the state a failure in the first step reports on
    // First sample: the initial state itself.
    Eigen::Index row = 0;
    std::vector<const double*> sptr(sens.size());
    for (size_t k = 0; k < sens.size(); ++k) {
      sptr[k] = start_s[k].data();
      S1.col(static_cast<Eigen::Index>(k)) = start_s[k];
      Sd1.col(static_cast<Eigen::Index>(k)) = start_sp[k];
    }
    ts1 = times.front();
    recordSample(r, row++, times.front(), start_y.data(), start_yp.data(), sptr);
    for (size_t k = 0; k < sens.size(); ++k) sptr[k] = ss[k].data();

    double tret = times.front();
    int flag = IDA_SUCCESS;
    while (row < nt) {
      flag = IDASolve(ida, times.back(), &tret, ytmp, yp, IDA_ONE_STEP);
      if (error) std::rethrow_exception(error);
      if (flag < 0) break;
      history.push(tret, serialData(ytmp));  // y(tret): the last successful step
      if (!floored) {
        double h = 0;
        check(IDAGetLastStep(ida, &h), "IDAGetLastStep");
        if (std::abs(h) >= min_step) check(IDASetMinStep(ida, min_step), "IDASetMinStep"), floored = true;
      }
      // Outputs passed by this step, interpolated from IDAS's history.
      if (!sens.empty()) loadSensitivityEnd(tret);
      if (row < nt && times[static_cast<size_t>(row)] <= tret * (1 + 1e-15)) {
        loadInterpolant(tret);
        if (!sens.empty()) loadSensitivityPolynomials();
      }
      if (batch_outputs) {
        const Eigen::Index first = row;
        while (row < nt && times[static_cast<size_t>(row)] <= tret * (1 + 1e-15)) ++row;
        recordBatch(r, first, static_cast<int>(row - first), tret);
      }
      while (row < nt && times[static_cast<size_t>(row)] <= tret * (1 + 1e-15)) {
        const double t = times[static_cast<size_t>(row)];
        evalInterpolant(std::min(t, tret));
        if (!sens.empty()) evalSensitivities(std::min(t, tret));
        recordSample(r, row++, t, ys.data(), yds.data(), sptr);
      }
      sum.t_end = tret;
      sum.singularity_measure = monitor.afterStep(history.newestTime(), history.newest(), LS, A);
      if (sum.singularity_measure < opt.singular_threshold) {
        flag = IDA_SUCCESS;
        sum.termination = Termination::Singular;
        sum.reason = StopReason::SingularConfiguration;
        sum.cause = monitor.stopCause(sum.singularity_measure);
        break;
      }
      if (monitor.foldAhead(tret, history, sum)) break;
      if (flag == IDA_TSTOP_RETURN) break;
    }
    fillCounters(sum);
    sum.ida_flag = flagName(flag);
    if (flag < 0) {
      sum.singularity_measure = monitor.afresh(history.newestTime(), history.newest(), LS, A);
      // Close to a dead centre the solution's rates grow without bound and IDAS
      // fails just before the threshold is reached: say so.
      sum.termination = sum.singularity_measure < 0.1 ? Termination::Singular : Termination::Failure;
      sum.reason = sum.termination == Termination::Singular ? StopReason::SingularConfiguration
                                                            : StopReason::IntegratorFailure;
      sum.cause = sum.termination == Termination::Singular
                      ? SingularityMonitor::singularCause(sum.singularity_measure)
                      : std::string("integrator failure: ") + ida_message;
    } else if (row < nt && sum.termination == Termination::Success) {
      sum.termination = Termination::Failure;
      sum.reason = StopReason::StoppedEarly;
      sum.cause = "stopped before the last output time";
    }
    finish(row);
  }

  double min_step = 0;  ///< the floor of the step size [s]

  /// The first step: opt.initial_step if set; otherwise (kinematic analysis)
  /// the step whose first-order error h^2/2 |y''| is a fixed fraction of the
  /// tolerance, in IDAS's weights 1 / (rtol |y| + atol). A fixed 1e-5 s cost
  /// the reference four-bar 7 of its 23 steps at 1e-5 and 4 of 56 at 3e-9
  /// (steps grow by at most 4x), and its errors were no smaller; near a dead
  /// centre, where y'' is large, this starts smaller.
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
const Model& Simulator::model() const { return impl_->model; }
const SimulatorOptions& Simulator::options() const { return impl_->opt; }

}  // namespace mechsynth::multibody
