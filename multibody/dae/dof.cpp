#include "mechsynth/multibody/dae/dof.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include <Eigen/Dense>
#include <Eigen/SparseCholesky>
#include <SuiteSparseQR.hpp>

namespace mechsynth::multibody {

Eigen::MatrixXd constraintJacobian(const Constraints& c, const GeometryT<double>& g, const double* q) {
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(c.nc(), c.nq());
  Frames<double> f;
  c.frames(q, f);
  c.forEachPhiq(g, q, f, [&](int r, int k, double v) { J(r, k) += v; });
  return J;
}

std::vector<char> lengthRows(const Constraints& c, const GeometryT<double>& g, const double* q) {
  std::vector<char> length(static_cast<size_t>(c.nc()), 0);
  Frames<double> f;
  c.frames(q, f);
  c.forEachPhiq(g, q, f, [&](int r, int k, double v) {
    if (k % 3 != 2 && v != 0.0) length[static_cast<size_t>(r)] = 1;
  });
  return length;
}

double normalisedDeterminant(Eigen::MatrixXd a) {
  const Eigen::Index n = a.rows();
  double rows = 1.0;
  for (Eigen::Index r = 0; r < n; ++r) rows *= a.row(r).norm();
  if (!(rows > 0.0)) return 0.0;
  // LU with partial pivoting in plain loops: the matrices are small, and
  // Eigen's blocked LU costs more in allocations than in arithmetic.
  double det = 1.0;
  for (Eigen::Index k = 0; k < n; ++k) {
    Eigen::Index p = k;
    for (Eigen::Index i = k + 1; i < n; ++i)
      if (std::abs(a(i, k)) > std::abs(a(p, k))) p = i;
    if (a(p, k) == 0.0) return 0.0;
    if (p != k) a.row(k).swap(a.row(p)), det = -det;
    det *= a(k, k);
    const double inv = 1.0 / a(k, k);
    for (Eigen::Index j = k + 1; j < n; ++j) {
      const double f = a(k, j) * inv;
      if (f == 0.0) continue;
      for (Eigen::Index i = k + 1; i < n; ++i) a(i, j) -= a(i, k) * f;
    }
  }
  return det / rows;
}

namespace {

struct Entry {
  int row, col;
  double value;
};

// The rows of one group (entries in local columns 0 .. n-1) that depend on
// the others, by a rank-revealing sparse QR of the group's Phi_q^T (n x m).
// SuiteSparseQR squeezes R to its rank's rows: a column of A E holds a row's
// leading entry exactly when it brings a new direction.
std::vector<int> sparseDependentRows(const std::vector<int>& rows, const std::vector<std::vector<const Entry*>>& of_row,
                                     const std::vector<int>& local, int n, double tol, int* rank) {
  cholmod_common cc;
  cholmod_l_start(&cc);
  const auto m = static_cast<SuiteSparse_long>(rows.size());
  size_t nnz = 0;
  for (int r : rows) nnz += of_row[static_cast<size_t>(r)].size();
  cholmod_triplet* T = cholmod_l_allocate_triplet(n, m, nnz, 0, CHOLMOD_REAL, &cc);
  auto* ti = static_cast<SuiteSparse_long*>(T->i);
  auto* tj = static_cast<SuiteSparse_long*>(T->j);
  auto* tx = static_cast<double*>(T->x);
  size_t k = 0;
  for (SuiteSparse_long j = 0; j < m; ++j)
    for (const Entry* e : of_row[static_cast<size_t>(rows[static_cast<size_t>(j)])]) {
      ti[k] = local[static_cast<size_t>(e->col)], tj[k] = j, tx[k] = e->value;
      ++k;
    }
  T->nnz = nnz;
  cholmod_sparse* A = cholmod_l_triplet_to_sparse(T, nnz, &cc);
  cholmod_sparse* R = nullptr;
  SuiteSparse_long* E = nullptr;
  const SuiteSparse_long r = SuiteSparseQR<double>(SPQR_ORDERING_DEFAULT, tol, 0, A, &R, &E, &cc);
  std::vector<char> live(static_cast<size_t>(m), 0);
  std::vector<char> led(R ? static_cast<size_t>(R->nrow) : 0, 0);
  if (R) {
    const auto* p = static_cast<const SuiteSparse_long*>(R->p);
    const auto* i = static_cast<const SuiteSparse_long*>(R->i);
    const auto* x = static_cast<const double*>(R->x);
    for (SuiteSparse_long j = 0; j < static_cast<SuiteSparse_long>(R->ncol); ++j)
      for (SuiteSparse_long q = p[j]; q < p[j + 1]; ++q)
        if (x[q] != 0.0 && !led[static_cast<size_t>(i[q])]) {
          led[static_cast<size_t>(i[q])] = 1;
          live[static_cast<size_t>(E ? E[j] : j)] = 1;
        }
  }
  std::vector<int> dependent;
  for (SuiteSparse_long j = 0; j < m; ++j)
    if (!live[static_cast<size_t>(j)]) dependent.push_back(rows[static_cast<size_t>(j)]);
  *rank = static_cast<int>(r);
  cholmod_l_free_sparse(&R, &cc);
  if (E) cholmod_l_free(static_cast<size_t>(m), sizeof(SuiteSparse_long), E, &cc);
  cholmod_l_free_sparse(&A, &cc);
  cholmod_l_free_triplet(&T, &cc);
  cholmod_l_finish(&cc);
  return dependent;
}

}  // namespace

DofReport analyseDof(const Constraints& c, const GeometryT<double>& g, double tolerance, int dense_limit) {
  DofReport rep;
  rep.nq = c.nq();
  rep.nc = c.nc();
  // Phi_q's entries, and the groups of coordinates that rows couple: bodies
  // joined by nothing have independent rows, so each group is analysed on
  // its own (1,000 bodies each pinned to ground: 1,000 tiny problems, not
  // one of 3,000 x 3,000).
  Frames<double> f;
  c.frames(g.q0.data(), f);
  std::vector<Entry> entries;
  c.forEachPhiq(g, g.q0.data(), f, [&](int r, int k, double v) { entries.push_back({r, k, v}); });
  std::vector<int> parent(static_cast<size_t>(rep.nq));
  std::iota(parent.begin(), parent.end(), 0);
  auto root = [&](int k) {
    while (parent[static_cast<size_t>(k)] != k) k = parent[static_cast<size_t>(k)] = parent[static_cast<size_t>(parent[static_cast<size_t>(k)])];
    return k;
  };
  std::vector<int> rowCoordinate(static_cast<size_t>(rep.nc), -1);
  double scale = 1.0;
  for (const auto& e : entries) {
    scale = std::max(scale, std::abs(e.value));
    int& first = rowCoordinate[static_cast<size_t>(e.row)];
    if (first < 0) first = e.col;
    else parent[static_cast<size_t>(root(e.col))] = root(first);
  }
  // Each group: its coordinates numbered locally, its rows in their order.
  std::vector<int> group(static_cast<size_t>(rep.nq)), local(static_cast<size_t>(rep.nq));
  std::vector<int> groupSize;
  std::vector<int> groupOfRoot(static_cast<size_t>(rep.nq), -1);
  for (int k = 0; k < rep.nq; ++k) {
    int& gr = groupOfRoot[static_cast<size_t>(root(k))];
    if (gr < 0) gr = static_cast<int>(groupSize.size()), groupSize.push_back(0);
    group[static_cast<size_t>(k)] = gr;
    local[static_cast<size_t>(k)] = groupSize[static_cast<size_t>(gr)]++;
  }
  std::vector<std::vector<int>> rowsOf(groupSize.size());
  std::vector<std::vector<const Entry*>> entriesOfRow(static_cast<size_t>(rep.nc));
  for (const auto& e : entries) entriesOfRow[static_cast<size_t>(e.row)].push_back(&e);
  for (int r = 0; r < rep.nc; ++r) {
    if (rowCoordinate[static_cast<size_t>(r)] < 0) {
      rep.redundant.push_back(r);  // a row of zeros constrains nothing
      continue;
    }
    rowsOf[static_cast<size_t>(group[static_cast<size_t>(rowCoordinate[static_cast<size_t>(r)])])].push_back(r);
  }
  // Greedy row selection within each group: a row is redundant if it lies
  // (numerically) in the span of the rows kept before it. Orthogonalise each
  // row against the kept ones, whose orthonormal directions are the first
  // `kept` columns of one matrix.
  for (size_t gr = 0; gr < groupSize.size(); ++gr) {
    const Eigen::Index n = groupSize[gr];
    if (n > dense_limit) {
      int rank = 0;
      for (int r : sparseDependentRows(rowsOf[gr], entriesOfRow, local, static_cast<int>(n), tolerance * scale, &rank))
        rep.redundant.push_back(r);
      rep.rank += rank;
      continue;
    }
    Eigen::MatrixXd basis(n, std::min<Eigen::Index>(static_cast<Eigen::Index>(rowsOf[gr].size()), n));
    Eigen::VectorXd v(n);
    Eigen::Index kept = 0;
    for (int r : rowsOf[gr]) {
      v.setZero();
      for (const Entry* e : entriesOfRow[static_cast<size_t>(r)]) v(local[static_cast<size_t>(e->col)]) += e->value;
      const double norm0 = v.norm();
      for (Eigen::Index b = 0; b < kept; ++b) v -= basis.col(b).dot(v) * basis.col(b);
      if (v.norm() <= tolerance * std::max(norm0, scale) || kept == basis.cols()) {
        rep.redundant.push_back(r);
      } else {
        basis.col(kept++) = v.normalized();
      }
    }
    rep.rank += static_cast<int>(kept);
  }
  std::sort(rep.redundant.begin(), rep.redundant.end());
  rep.dof = rep.nq - rep.rank;
  return rep;
}

ConstraintConditioning constraintConditioning(const Constraints& c, const GeometryT<double>& g, const double* q,
                                              double weak_below) {
  Frames<double> f;
  c.frames(q, f);
  std::vector<Eigen::Triplet<double>> entries;
  std::vector<double> norm(static_cast<size_t>(c.nc()), 0.0);
  c.forEachPhiq(g, q, f, [&](int r, int k, double v) {
    entries.emplace_back(r, k, v);
    norm[static_cast<size_t>(r)] += v * v;
  });
  for (auto& e : entries) {
    const double n = norm[static_cast<size_t>(e.row())];
    e = Eigen::Triplet<double>(e.row(), e.col(), n > 0.0 ? e.value() / std::sqrt(n) : 0.0);
  }
  Eigen::SparseMatrix<double> J(c.nc(), c.nq());
  J.setFromTriplets(entries.begin(), entries.end());
  const Eigen::SparseMatrix<double> G = J * J.transpose();
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(G);
  ConstraintConditioning out;
  if (ldlt.info() != Eigen::Success) return {0.0, 0.0, {}};
  const Eigen::VectorXd d = ldlt.vectorD();
  double log_det = 0.0, smallest = d.size() ? d.maxCoeff() : 1.0;
  for (Eigen::Index i = 0; i < d.size(); ++i) {
    if (!(d(i) > 0.0)) return {0.0, 0.0, {}};
    log_det += std::log(d(i));
    smallest = std::min(smallest, d(i));
  }
  out.measure = std::exp(0.5 * log_det);
  out.smallest = std::sqrt(smallest);
  if (weak_below > 0.0) {  // pivot i belongs to row P^-1(i) (the fill-reducing ordering)
    const auto perm = ldlt.permutationPinv();
    for (Eigen::Index i = 0; i < d.size(); ++i)
      if (std::sqrt(d(i)) < weak_below) out.weak.push_back(perm.indices()(i));
    std::sort(out.weak.begin(), out.weak.end());
  }
  return out;
}

}  // namespace mechsynth::multibody
