#include "multibody/dense_linear_solver.hpp"

#include <Eigen/Dense>
#include <sunmatrix/sunmatrix_dense.h>

namespace mechsynth::multibody {

namespace {

struct Content {
  Eigen::PartialPivLU<Eigen::MatrixXd> lu;
  int n;
  sunindextype last_flag = 0;
};
Content& content(SUNLinearSolver S) { return *static_cast<Content*>(S->content); }

SUNLinearSolver_Type getType(SUNLinearSolver) { return SUNLINEARSOLVER_DIRECT; }

int setup(SUNLinearSolver S, SUNMatrix A) {
  auto& c = content(S);
  const Eigen::Map<const Eigen::MatrixXd> M(SM_DATA_D(A), c.n, c.n);
  c.lu.compute(M);
  // A zero pivot is a recoverable failure: IDAS retries with a smaller step.
  const double piv = c.lu.matrixLU().diagonal().cwiseAbs().minCoeff();
  c.last_flag = (piv > 0.0 && std::isfinite(piv)) ? 0 : 1;
  return c.last_flag == 0 ? SUNLS_SUCCESS : SUNLS_LUFACT_FAIL;
}

int solve(SUNLinearSolver S, SUNMatrix, N_Vector x, N_Vector b, realtype) {
  auto& c = content(S);
  Eigen::Map<Eigen::VectorXd> xv(N_VGetArrayPointer(x), c.n);
  const Eigen::Map<const Eigen::VectorXd> bv(N_VGetArrayPointer(b), c.n);
  xv = c.lu.solve(bv);
  return SUNLS_SUCCESS;
}

sunindextype lastFlag(SUNLinearSolver S) { return content(S).last_flag; }

int freeSolver(SUNLinearSolver S) {
  if (!S) return SUNLS_SUCCESS;
  delete static_cast<Content*>(S->content);
  S->content = nullptr;
  SUNLinSolFreeEmpty(S);
  return SUNLS_SUCCESS;
}

}  // namespace

SUNLinearSolver newEigenDenseSolver(int n, SUNContext ctx) {
  SUNLinearSolver S = SUNLinSolNewEmpty(ctx);
  if (!S) return nullptr;
  S->ops->gettype = getType;
  S->ops->setup = setup;
  S->ops->solve = solve;
  S->ops->lastflag = lastFlag;
  S->ops->free = freeSolver;
  S->content = new Content{Eigen::PartialPivLU<Eigen::MatrixXd>(n), n};
  return S;
}

}  // namespace mechsynth::multibody
