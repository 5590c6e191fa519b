// IDAS's corrector for kinematic analysis, where the residual F = Phi(q, t)
// has no q' in it: Newton's method with the Jacobian Phi_q evaluated at every
// step's predictor, whose first iterate is accepted when its correction is
// within the tolerance's scale.
//
// Why: with an exact Jacobian at the predictor, Newton's error after one
// iteration is quadratic in the correction d, |e1| ~ |Phi_q^-1| |Phi_qq| |d|^2
// -- for a correction of the size of the tolerance (1e-7 mm on a 100 mm
// linkage) some 1e-5 of it even at 1e-6 of the start's singularity measure.
// IDAS's own test cannot see that: after every change of step size it assumes
// a slow rate (its constant starts at 100) and insists on a second iteration,
// and it keeps a Jacobian over steps of constant size, so that the second
// iteration is needed. Measured on the reference four-bar (200 sets, 1e-9):
// with IDAS's rules 1.5 Newton iterations and 1.35 sensitivity iterations
// (each 6 solves) per step, 63 steps, 4.2 error-test failures; with this
// solver 1 and 1, 59.5 steps, 0.04 failures, and the worst error against
// the closed form 4.4e-8 instead of 2.5e-7 mm (the corrector is exact at
// every step, not only at those where IDAS refactored).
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
