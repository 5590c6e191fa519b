// Degrees of freedom from the rank of the constraint Jacobian Phi_q at t = 0,
// not from Gruebler's count, so that redundant constraints are found and
// named (a parallelogram's extra bar, a driver that fights a joint).
#pragma once

#include <string>
#include <vector>

#include "mechsynth/multibody/dae/constraints.hpp"

namespace mechsynth::multibody {

struct DofReport {
  int nq = 0, nc = 0, rank = 0;
  int dof = 0;                     ///< nq - rank
  std::vector<int> redundant;      ///< constraint rows dependent on earlier ones
};

/// Groups of more coordinates than this are analysed by a sparse QR.
inline constexpr int kDenseRankLimit = 300;

/// Rank analysis of Phi_q(q0) for the geometry g; `tolerance` relative to
/// the largest entry. Each group of coordinates that rows couple is analysed
/// on its own: up to dense_limit coordinates row by row in the model's order
/// (a row is redundant if it lies in the span of the rows before it), beyond
/// it by SuiteSparseQR's rank-revealing QR of the group's Phi_q^T (time close
/// to linear for a chain), whose redundant rows are those that pivot on no
/// new direction in its fill-reducing order.
DofReport analyseDof(const Constraints& c, const GeometryT<double>& g, double tolerance = 1e-9,
                     int dense_limit = kDenseRankLimit);

/// How far Phi_q(q) is from losing rank, from a sparse LDL^T of G G^T (G the
/// row-normalised Phi_q, so the pivots are at most about 1), linear in the
/// size of a chain.
struct ConstraintConditioning {
  double measure = 1.0;   ///< sqrt(det(G G^T)): 1 for orthogonal rows, 0 at a singular configuration
  double smallest = 1.0;  ///< sqrt of the smallest pivot: about the smallest singular value of G,
                          ///< where the measure is their product (40 parallelograms: 40 small ones)
  std::vector<int> weak;  ///< rows whose pivot's sqrt is below `weak_below`: those nearly dependent
};
ConstraintConditioning constraintConditioning(const Constraints& c, const GeometryT<double>& g, const double* q,
                                              double weak_below = 0.0);

/// Per row of c: 1 where it moves a body's origin (a row of lengths), 0 for
/// one of angles alone: the unit its residual is measured in.
std::vector<char> lengthRows(const Constraints& c, const GeometryT<double>& g, const double* q);

/// Phi_q(q), dense (nc x nq).
Eigen::MatrixXd constraintJacobian(const Constraints& c, const GeometryT<double>& g, const double* q);

/// det A / prod_i |row_i(A)| of a square A, signed: for A = Phi_q the
/// singularity measure before its absolute value, smooth in q.
double normalisedDeterminant(Eigen::MatrixXd A);

}  // namespace mechsynth::multibody
