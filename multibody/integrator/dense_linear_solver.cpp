#include "mechsynth/multibody/integrator/dense_linear_solver.hpp"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include <sunmatrix/sunmatrix_dense.h>

#include "mechsynth/multibody/integrator/fast_nvector.hpp"

namespace mechsynth::multibody {

namespace {

struct Content {
  int n;
  double* lu = nullptr;  // the factorised SUNDenseMatrix data (column-major)
  std::vector<int> pivot;
  std::vector<double> inv_diag;  // 1 / U_kk: multiplications instead of divisions in solve
  std::vector<double> row_sq;    // scratch for the measure: squared row norms
  std::vector<double> many;      // (n x count) row by row, for smallDenseSolveMany
  double measure = 0.0;
  sunindextype last_flag = 0;
};
Content& content(SUNLinearSolver S) { return *static_cast<Content*>(S->content); }

SUNLinearSolver_Type getType(SUNLinearSolver) { return SUNLINEARSOLVER_DIRECT; }

// The LU of A in place; N > 0 fixes the size at compile time (the loops
// unroll), N = 0 takes it from the solver.
template <int N>
int setupLU(SUNLinearSolver S, SUNMatrix A) {
  auto& c = content(S);
  const int n = N > 0 ? N : c.n;
  double* a = SM_DATA_D(A);
  c.lu = a;
  // |row_i|^2 for the measure, before the rows are overwritten (column by
  // column: contiguous, and one square root at the end instead of n)
  double* row_sq = c.row_sq.data();
  std::fill_n(row_sq, n, 0.0);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) row_sq[i] += a[i + j * n] * a[i + j * n];
  // measure^2 = prod_k pivot_k^2 / |row_k|^2 (any pairing gives the
  // product); logarithms only if that underflows (they cost more than the LU).
  double measure = 1.0;
  for (int k = 0; k < n; ++k) {
    int p = k;
    double best = std::abs(a[k + k * n]);
    for (int i = k + 1; i < n; ++i)
      if (std::abs(a[i + k * n]) > best) best = std::abs(a[i + k * n]), p = i;
    c.pivot[static_cast<size_t>(k)] = p;
    if (!(best > 0.0) || !std::isfinite(best)) {
      c.measure = 0.0;
      c.last_flag = k + 1;
      return SUNLS_LUFACT_FAIL;  // recoverable: IDAS retries with a smaller step
    }
    if (p != k)
      for (int j = 0; j < n; ++j) std::swap(a[k + j * n], a[p + j * n]);
    measure *= best * best / row_sq[k];
    const double inv = 1.0 / a[k + k * n];
    c.inv_diag[static_cast<size_t>(k)] = inv;
    for (int i = k + 1; i < n; ++i) a[i + k * n] *= inv;
    for (int j = k + 1; j < n; ++j) {
      const double akj = a[k + j * n];
      if (akj == 0.0) continue;
      double* col = a + j * n;
      const double* lk = a + k * n;
      for (int i = k + 1; i < n; ++i) col[i] -= lk[i] * akj;
    }
  }
  if (measure > 1e-300) {
    measure = std::sqrt(measure);
  } else {
    double log_measure = 0.0;
    for (int k = 0; k < n; ++k) log_measure += std::log(std::abs(a[k + k * n])) - 0.5 * std::log(row_sq[k]);
    measure = std::exp(log_measure);
  }
  c.measure = measure;
  c.last_flag = 0;
  return SUNLS_SUCCESS;
}

int solve(SUNLinearSolver S, SUNMatrix, N_Vector x, N_Vector b, realtype) {
  auto& c = content(S);
  const int n = c.n;
  const double* a = c.lu;
  double* xv = serialData(x);
  const double* bv = serialData(b);
  if (xv != bv)
    for (int i = 0; i < n; ++i) xv[i] = bv[i];
  for (int k = 0; k < n; ++k) {
    const int p = c.pivot[static_cast<size_t>(k)];
    if (p != k) std::swap(xv[k], xv[p]);
  }
  for (int j = 0; j < n; ++j) {  // L y = P b (unit diagonal)
    const double yj = xv[j];
    if (yj == 0.0) continue;
    for (int i = j + 1; i < n; ++i) xv[i] -= a[i + j * n] * yj;
  }
  const double* inv = c.inv_diag.data();
  for (int j = n - 1; j >= 0; --j) {  // U x = y
    xv[j] *= inv[j];
    const double xj = xv[j];
    for (int i = 0; i < j; ++i) xv[i] -= a[i + j * n] * xj;
  }
  return SUNLS_SUCCESS;
}

// B = A^-1 B for count right-hand sides (smallDenseSolveMany); N, M > 0 fix
// the sizes at compile time (the loops unroll).
template <int N, int M>
void solveManyLU(SUNLinearSolver S, N_Vector* b, int count) {
  auto& c = content(S);
  const auto n = static_cast<size_t>(N > 0 ? N : c.n), m = static_cast<size_t>(M > 0 ? M : count);
  const double* a = c.lu;
  c.many.resize(n * m);
  double* X = c.many.data();  // X[i m + k] = b_k[i], rows in pivoted order
  for (size_t k = 0; k < m; ++k) {
    const double* bk = serialData(b[k]);
    for (size_t i = 0; i < n; ++i) X[i * m + k] = bk[i];
  }
  for (size_t i = 0; i < n; ++i) {
    const auto p = static_cast<size_t>(c.pivot[i]);
    if (p != i) std::swap_ranges(X + i * m, X + (i + 1) * m, X + p * m);
  }
  for (size_t j = 0; j < n; ++j) {  // L Y = P B (unit diagonal)
    const double* yj = X + j * m;
    for (size_t i = j + 1; i < n; ++i) {
      const double l = a[i + j * n];
      double* yi = X + i * m;
      for (size_t k = 0; k < m; ++k) yi[k] -= l * yj[k];
    }
  }
  for (size_t j = n; j-- > 0;) {  // U X = Y
    double* xj = X + j * m;
    const double inv = c.inv_diag[j];
    for (size_t k = 0; k < m; ++k) xj[k] *= inv;
    for (size_t i = 0; i < j; ++i) {
      const double u = a[i + j * n];
      double* xi = X + i * m;
      for (size_t k = 0; k < m; ++k) xi[k] -= u * xj[k];
    }
  }
  for (size_t k = 0; k < m; ++k) {
    double* bk = serialData(b[k]);
    for (size_t i = 0; i < n; ++i) bk[i] = X[i * m + k];
  }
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

SUNLinearSolver newSmallDenseSolver(int n, SUNContext ctx) {
  SUNLinearSolver S = SUNLinSolNewEmpty(ctx);
  if (!S) return nullptr;
  S->ops->gettype = getType;
  S->ops->setup = n == 6 ? setupLU<6> : n == 9 ? setupLU<9> : setupLU<0>;  // the four-bar with and without its crank
  S->ops->solve = solve;
  S->ops->lastflag = lastFlag;
  S->ops->free = freeSolver;
  auto* c = new Content;
  c->n = n;
  c->pivot.resize(static_cast<size_t>(n));
  c->inv_diag.resize(static_cast<size_t>(n));
  c->row_sq.resize(static_cast<size_t>(n));
  S->content = c;
  return S;
}

double smallDenseMeasure(SUNLinearSolver S) { return content(S).measure; }

void smallDenseSolveMany(SUNLinearSolver S, N_Vector* b, int count) {
  // unrolled for the reference four-bar's 6 unknowns and 6 parameters
  if (content(S).n == 6 && count == 6) return solveManyLU<6, 6>(S, b, count);
  solveManyLU<0, 0>(S, b, count);
}

}  // namespace mechsynth::multibody
