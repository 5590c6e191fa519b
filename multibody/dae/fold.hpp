// Where a fully driven mechanism's motion ends: the fold of the position
// problem Phi(q, t) = 0, the dead centre at which Phi_q loses rank and the
// driven motion cannot go on. Near it q(t) behaves like sqrt(t* - t), so an
// integrator crawls towards it in ever smaller steps (on the reference
// four-bar, 100 of a singular run's 225 steps are spent below a tenth of the
// start's singularity measure). The fold itself is a regular root of the
// extended system
//   Phi(q, t) = 0,   sigma(q) = det Phi_q(q) / prod_i |row_i(Phi_q)| = 0
// in the unknowns (q, t), so Newton's method finds it in a few iterations
// from a point of the motion close to it.
#pragma once

#include <Eigen/Core>

#include "mechsynth/multibody/dae/constraints.hpp"

namespace mechsynth::multibody {

struct FoldPoint {
  bool found = false;   ///< Newton converged to a root of the extended system
  double t = 0.0;       ///< [s]
  Eigen::VectorXd q;    ///< the configuration at the fold
  int iterations = 0;
};

/// Newton's method on the extended system from (q, t), for a square Phi_q
/// (kinematic analysis). Not found if it does not converge in max_iterations
/// or moves t by more than max_dt.
FoldPoint locateFold(const Constraints& c, const GeometryT<double>& g, const double* q, double t, double max_dt,
                     int max_iterations = 10);

}  // namespace mechsynth::multibody
