// A SUNLinearSolver for small dense systems: LU with partial pivoting in
// place on the SUNDenseMatrix that IDAS fills, in plain loops that the
// compiler optimises (SUNDIALS' dense solver spent much of its time in an
// unoptimised back-substitution, and Eigen's general LU is tuned for large
// blocks). Each factorisation also yields the row-normalised determinant
// |det A| / prod_i |row_i(A)|, which for kinematic analysis (A = Phi_q) is
// the singularity measure, free of charge.
#pragma once

#include <sundials/sundials_linearsolver.h>
#include <sundials/sundials_nvector.h>

namespace mechsynth::multibody {

SUNLinearSolver newSmallDenseSolver(int n, SUNContext ctx);

/// The row-normalised |det| of the matrix last factorised (0 if singular).
double smallDenseMeasure(SUNLinearSolver S);

/// b_k = A^-1 b_k for count right-hand sides at once, in place, from the
/// last factorisation (of newSmallDenseSolver's S): the substitutions run
/// over all of them in their inner loop. The staggered sensitivity corrector
/// solves its ns systems this way instead of one IDAS call each.
void smallDenseSolveMany(SUNLinearSolver S, N_Vector* b, int count);

}  // namespace mechsynth::multibody
