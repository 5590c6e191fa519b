#include "mechsynth/multibody/integrator/fresh_newton.hpp"

#include <sunnonlinsol/sunnonlinsol_newton.h>

#include "mechsynth/multibody/integrator/dense_linear_solver.hpp"

// The staggered sensitivity corrector's vectors wrap one N_Vector per
// sensitivity; the header that says how is installed by scripts/
// build-sundials.sh (Debian's package leaves it out). Without it each system
// is solved through IDAS, one call each.
#if __has_include(<sundials/sundials_nvector_senswrapper.h>)
#include <sundials/sundials_nvector_senswrapper.h>
#define MECHSYNTH_BATCHED_SENS_SOLVE 1
#endif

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
  // IDAS's callbacks and memory: the inner solver calls them through this
  // wrapper, which may solve the linear systems itself.
  SUNNonlinSolSysFn ida_sys = nullptr;
  SUNNonlinSolLSetupFn ida_lsetup = nullptr;
  SUNNonlinSolLSolveFn ida_lsolve = nullptr;
  void* ida_mem = nullptr;
  SUNLinearSolver batched = nullptr;  // small dense solver for all sensitivity systems at once
};
Content& content(SUNNonlinearSolver S) { return *static_cast<Content*>(S->content); }
Content& outer(void* S) { return content(static_cast<SUNNonlinearSolver>(S)); }

int sys(N_Vector ycor, N_Vector F, void* S) { return outer(S).ida_sys(ycor, F, outer(S).ida_mem); }
int lsetup(booleantype jbad, booleantype* jcur, void* S) { return outer(S).ida_lsetup(jbad, jcur, outer(S).ida_mem); }
int lsolve(N_Vector b, void* S) {
  auto& c = outer(S);
#ifdef MECHSYNTH_BATCHED_SENS_SOLVE
  // What IDAS's staggered solve does per system (idaLsSolve, direct solver),
  // but for all of them at once. IDAS would also scale by 2 / (1 + cj /
  // cj_setup); that ratio is 1 here: the state corrector of the same step
  // set the Jacobian up at this cj (fresh_newton.hpp).
  if (c.batched) {
    smallDenseSolveMany(c.batched, NV_VECS_SW(b), NV_NVECS_SW(b));
    return 0;
  }
#endif
  return c.ida_lsolve(b, c.ida_mem);
}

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
  c.ida_mem = mem;
  return SUNNonlinSolSolve(c.inner, y0, ycor, w, tol, c.force_setup ? SUNTRUE : callLSetup, S);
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
int setSysFn(SUNNonlinearSolver S, SUNNonlinSolSysFn f) {
  content(S).ida_sys = f;
  return SUNNonlinSolSetSysFn(content(S).inner, f ? sys : nullptr);
}
int setLSetupFn(SUNNonlinearSolver S, SUNNonlinSolLSetupFn f) {
  content(S).ida_lsetup = f;
  return SUNNonlinSolSetLSetupFn(content(S).inner, f ? lsetup : nullptr);
}
int setLSolveFn(SUNNonlinearSolver S, SUNNonlinSolLSolveFn f) {
  content(S).ida_lsolve = f;
  return SUNNonlinSolSetLSolveFn(content(S).inner, f ? lsolve : nullptr);
}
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

SUNNonlinearSolver wrap(SUNNonlinearSolver inner, bool force_setup, SUNLinearSolver batched, SUNContext ctx) {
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
  auto* c = new Content;
  c->inner = inner;
  c->force_setup = force_setup;
  c->batched = batched;
  S->content = c;
  return S;
}

}  // namespace

SUNNonlinearSolver newFreshJacobianNewton(N_Vector y, SUNContext ctx) {
  return wrap(SUNNonlinSol_Newton(y, ctx), true, nullptr, ctx);
}

SUNNonlinearSolver newFreshJacobianNewtonSens(int count, N_Vector y, SUNLinearSolver dense, SUNContext ctx) {
  return wrap(SUNNonlinSol_NewtonSens(count, y, ctx), false, dense, ctx);
}

}  // namespace mechsynth::multibody
