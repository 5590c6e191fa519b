// IDAS's corrector for kinematic analysis, where the residual F = Phi(q, t)
// has no q' in it: Newton's method with the Jacobian Phi_q evaluated at every
// step's predictor, whose first iterate is accepted when its correction is
// within the tolerance's scale.
//
// Why: with the Jacobian exact at the predictor, one iteration's error is
// quadratic in a correction of the tolerance's size, which IDAS's own test
// cannot see (it insists on a second iteration after every change of step
// size). One Newton and one sensitivity iteration per step, and an exact
// corrector at every step (docs/engineering-notes.md has the measurements).
//
// The solver wraps SUNDIALS' Newton solver (state or staggered sensitivity
// form); everything but the setup decision and the first convergence test is
// SUNDIALS' own, and from the second iteration on IDAS's test decides.
#pragma once

#include <sundials/sundials_linearsolver.h>
#include <sundials/sundials_nonlinearsolver.h>

namespace mechsynth::multibody {

/// The state corrector: sets the Jacobian up at every step.
SUNNonlinearSolver newFreshJacobianNewton(N_Vector y, SUNContext ctx);

/// The staggered sensitivity corrector (count sensitivities): it runs right
/// after the state corrector of the same step, so its Jacobian is fresh.
/// With dense (the small dense solver IDAS factorises, or nullptr) it solves
/// all count systems in one call (dense_linear_solver.hpp) instead of
/// through IDAS, one call each.
SUNNonlinearSolver newFreshJacobianNewtonSens(int count, N_Vector y, SUNLinearSolver dense, SUNContext ctx);

}  // namespace mechsynth::multibody
