// A SUNLinearSolver for small dense systems: Eigen's partial-pivot LU on the
// SUNDenseMatrix that IDAS fills. SUNDIALS' own dense solver spends much of
// its time in an unoptimised back-substitution (see design notes).
#pragma once

#include <sundials/sundials_linearsolver.h>

namespace mechsynth::multibody {

SUNLinearSolver newEigenDenseSolver(int n, SUNContext ctx);

}  // namespace mechsynth::multibody
