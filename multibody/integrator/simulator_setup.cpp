// The simulator's IDAS session: its vectors, tolerances, linear and
// nonlinear solvers (dense or KLU, each dynamic form its sparse pattern),
// and the callbacks into the equations. Callbacks never let an exception
// cross into C: they store it and return -1.
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/SparseCore>

#include <idas/idas.h>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_klu.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunmatrix/sunmatrix_sparse.h>

#include "mechsynth/multibody/integrator/dense_linear_solver.hpp"
#include "mechsynth/multibody/integrator/fast_nvector.hpp"
#include "mechsynth/multibody/integrator/fresh_newton.hpp"
#include "mechsynth/multibody/integrator/simulator_impl.hpp"

namespace mechsynth::multibody {

int Simulator::Impl::res(realtype t, N_Vector y, N_Vector yp, N_Vector r, void* user) {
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

int Simulator::Impl::jacDense(realtype t, realtype cj, N_Vector y, N_Vector yp, N_Vector, SUNMatrix J, void* user, N_Vector, N_Vector, N_Vector) {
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

int Simulator::Impl::jacSparse(realtype t, realtype cj, N_Vector y, N_Vector yp, N_Vector, SUNMatrix J, void* user, N_Vector, N_Vector, N_Vector) {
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

int Simulator::Impl::resS(int ns, realtype t, N_Vector y, N_Vector yp, N_Vector, N_Vector* yS, N_Vector* ypS, N_Vector* rS, void* user, N_Vector, N_Vector, N_Vector) {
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

Simulator::Impl::Pattern Simulator::Impl::buildSparsePattern(DynamicForm form) {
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

void Simulator::Impl::useForm(DynamicForm form) {
  data.form = form;
  if (!sparse) return;
  const bool damped = form == DynamicForm::Damped;
  check(IDASetLinearSolver(ida, damped ? LS_damped : LS, damped ? A_damped : A), "IDASetLinearSolver");
  check(IDASetJacFn(ida, jacSparse), "IDASetJacFn");
  check(IDASetDeltaCjLSetup(ida, 1e-6), "IDASetDeltaCjLSetup");
}

void Simulator::Impl::create() {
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
  createSolvers();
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
  // the steps have grown past it (integrate(), simulator_run.cpp).
  min_step = opt.min_step_fraction * (times.back() - times.front());
  check(IDASetErrHandlerFn(ida, errorHandler, this), "IDASetErrHandlerFn");
  // The Jacobian changes along the motion: refactor whenever cj moves at all.
  check(IDASetDeltaCjLSetup(ida, 1e-6), "IDASetDeltaCjLSetup");
  if (!sens.empty()) createSensitivities();
}

void Simulator::Impl::createSolvers() {
  const auto n = static_cast<sunindextype>(eq.size());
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
}

void Simulator::Impl::createSensitivities() {
  const auto n = static_cast<sunindextype>(eq.size());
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

}  // namespace mechsynth::multibody
