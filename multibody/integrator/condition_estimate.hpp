// The reciprocal condition number of a sparse square matrix, estimated with
// KLU (Hager's 1-norm method on its LU factors: a few solves, linear in the
// factors' size). A singularity measure built on it does not depend on the
// model's size, where a determinant falls exponentially with the bodies.
#pragma once

#include <cstdint>

namespace mechsynth::multibody {

/// 1 / cond_1(A) for the n x n matrix A in compressed columns; 0 when KLU
/// finds A singular. No SUNDIALS type in the interface.
double reciprocalCondition(std::int64_t n, const std::int64_t* colptr, const std::int64_t* rowval, const double* values);

}  // namespace mechsynth::multibody
