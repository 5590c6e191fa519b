#include "multibody/fresh_newton.hpp"

#include <sunnonlinsol/sunnonlinsol_newton.h>

namespace mechsynth::multibody {

namespace {

/// The first correction's weighted RMS norm (1 = the tolerance) up to which
/// the first iterate is accepted: its error is then below 1e-3 of the
/// tolerance (header). Accepted steps have first corrections of up to ~6
/// (the error estimate is about a (k+1)-th of it); 3 would leave a second
/// iteration in one step of seven on the reference four-bar, 10 in none.
constexpr double kAcceptNorm = 10.0;

struct Content {
  SUNNonlinearSolver inner = nullptr;  // SUNDIALS' Newton solver
  bool force_setup = false;
  SUNNonlinSolConvTestFn ida_test = nullptr;  // IDAS's convergence test and its data
  void* ida_data = nullptr;
};
Content& content(SUNNonlinearSolver S) { return *static_cast<Content*>(S->content); }

int convTest(SUNNonlinearSolver inner, N_Vector ycor, N_Vector del, realtype tol, N_Vector ewt, void* outer) {
  auto& c = content(static_cast<SUNNonlinearSolver>(outer));
  int m = 0;
  SUNNonlinSolGetCurIter(inner, &m);
  if (m == 0 && N_VWrmsNorm(del, ewt) <= kAcceptNorm) return SUN_NLS_SUCCESS;
  return c.ida_test(inner, ycor, del, tol, ewt, c.ida_data);
}

SUNNonlinearSolver_Type getType(SUNNonlinearSolver S) { return SUNNonlinSolGetType(content(S).inner); }
int initialize(SUNNonlinearSolver S) { return SUNNonlinSolInitialize(content(S).inner); }
int solve(SUNNonlinearSolver S, N_Vector y0, N_Vector ycor, N_Vector w, realtype tol, booleantype callLSetup,
          void* mem) {
  auto& c = content(S);
  return SUNNonlinSolSolve(c.inner, y0, ycor, w, tol, c.force_setup ? SUNTRUE : callLSetup, mem);
}
int freeSolver(SUNNonlinearSolver S) {
  if (!S) return SUN_NLS_SUCCESS;
  if (S->content) {
    SUNNonlinSolFree(content(S).inner);
    delete static_cast<Content*>(S->content);
    S->content = nullptr;
  }
  SUNNonlinSolFreeEmpty(S);
  return SUN_NLS_SUCCESS;
}
int setSysFn(SUNNonlinearSolver S, SUNNonlinSolSysFn f) { return SUNNonlinSolSetSysFn(content(S).inner, f); }
int setLSetupFn(SUNNonlinearSolver S, SUNNonlinSolLSetupFn f) { return SUNNonlinSolSetLSetupFn(content(S).inner, f); }
int setLSolveFn(SUNNonlinearSolver S, SUNNonlinSolLSolveFn f) { return SUNNonlinSolSetLSolveFn(content(S).inner, f); }
int setConvTestFn(SUNNonlinearSolver S, SUNNonlinSolConvTestFn f, void* data) {
  auto& c = content(S);
  c.ida_test = f;
  c.ida_data = data;
  return SUNNonlinSolSetConvTestFn(c.inner, convTest, S);
}
int setMaxIters(SUNNonlinearSolver S, int n) { return SUNNonlinSolSetMaxIters(content(S).inner, n); }
int getNumIters(SUNNonlinearSolver S, long* n) { return SUNNonlinSolGetNumIters(content(S).inner, n); }
int getCurIter(SUNNonlinearSolver S, int* n) { return SUNNonlinSolGetCurIter(content(S).inner, n); }
int getNumConvFails(SUNNonlinearSolver S, long* n) { return SUNNonlinSolGetNumConvFails(content(S).inner, n); }

SUNNonlinearSolver wrap(SUNNonlinearSolver inner, bool force_setup, SUNContext ctx) {
  if (!inner) return nullptr;
  SUNNonlinearSolver S = SUNNonlinSolNewEmpty(ctx);
  if (!S) {
    SUNNonlinSolFree(inner);
    return nullptr;
  }
  S->ops->gettype = getType;
  S->ops->initialize = initialize;
  S->ops->solve = solve;
  S->ops->free = freeSolver;
  S->ops->setsysfn = setSysFn;
  S->ops->setlsetupfn = setLSetupFn;
  S->ops->setlsolvefn = setLSolveFn;
  S->ops->setctestfn = setConvTestFn;
  S->ops->setmaxiters = setMaxIters;
  S->ops->getnumiters = getNumIters;
  S->ops->getcuriter = getCurIter;
  S->ops->getnumconvfails = getNumConvFails;
  S->content = new Content{inner, force_setup, nullptr, nullptr};
  return S;
}

}  // namespace

SUNNonlinearSolver newFreshJacobianNewton(N_Vector y, SUNContext ctx) {
  return wrap(SUNNonlinSol_Newton(y, ctx), true, ctx);
}

SUNNonlinearSolver newFreshJacobianNewtonSens(int count, N_Vector y, SUNContext ctx) {
  return wrap(SUNNonlinSol_NewtonSens(count, y, ctx), false, ctx);
}

}  // namespace mechsynth::multibody
