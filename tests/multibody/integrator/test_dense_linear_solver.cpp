// The small dense solver (dense_linear_solver.hpp): its factorisation solves
// one or many right-hand sides as Eigen's LU does, and its measure is the
// row-normalised |det|.
#include <doctest/doctest.h>

#include <random>
#include <vector>

#include <Eigen/LU>
#include <nvector/nvector_serial.h>
#include <sunmatrix/sunmatrix_dense.h>

#include "mechsynth/multibody/integrator/dense_linear_solver.hpp"

using namespace mechsynth::multibody;

TEST_CASE("small dense solver: one and many right-hand sides against Eigen's LU, and the measure") {
  SUNContext ctx = nullptr;
  REQUIRE(SUNContext_Create(nullptr, &ctx) == 0);
  const int n = 6, count = 6;
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::MatrixXd A(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) A(i, j) = u(rng) * (j % 3 == 2 ? 100.0 : 1.0);  // Phi_q-like column scales
  A(0, 0) = 1e-3;  // a small leading entry: partial pivoting must swap
  SUNMatrix M = SUNDenseMatrix(n, n, ctx);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) SM_ELEMENT_D(M, i, j) = A(i, j);
  N_Vector tmpl = N_VNew_Serial(n, ctx);
  SUNLinearSolver S = newSmallDenseSolver(n, ctx);
  REQUIRE(SUNLinSolSetup(S, M) == SUNLS_SUCCESS);

  Eigen::MatrixXd B(n, count);
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < count; ++k) B(i, k) = u(rng);
  const Eigen::MatrixXd X = A.partialPivLu().solve(B);
  N_Vector* b = N_VCloneVectorArray(count, tmpl);
  for (int k = 0; k < count; ++k) Eigen::Map<Eigen::VectorXd>(N_VGetArrayPointer(b[k]), n) = B.col(k);
  smallDenseSolveMany(S, b, count);
  double worstMany = 0.0, worstOne = 0.0;
  for (int k = 0; k < count; ++k) {
    worstMany = std::max(worstMany, (Eigen::Map<Eigen::VectorXd>(N_VGetArrayPointer(b[k]), n) - X.col(k)).norm() / X.col(k).norm());
    Eigen::Map<Eigen::VectorXd>(N_VGetArrayPointer(b[k]), n) = B.col(k);
    REQUIRE(SUNLinSolSolve(S, M, b[k], b[k], 0.0) == SUNLS_SUCCESS);
    worstOne = std::max(worstOne, (Eigen::Map<Eigen::VectorXd>(N_VGetArrayPointer(b[k]), n) - X.col(k)).norm() / X.col(k).norm());
  }
  MESSAGE("relative error: many " << worstMany << ", one " << worstOne);
  CHECK(worstMany < 1e-12);
  CHECK(worstOne < 1e-12);
  double rows = 1.0;
  for (int i = 0; i < n; ++i) rows *= A.row(i).norm();
  CHECK(smallDenseMeasure(S) == doctest::Approx(std::abs(A.determinant()) / rows).epsilon(1e-10));

  N_VDestroyVectorArray(b, count);
  SUNLinSolFree(S);
  N_VDestroy(tmpl);
  SUNMatDestroy(M);
  SUNContext_Free(&ctx);
}
