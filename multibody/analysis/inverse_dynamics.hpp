// Inverse dynamics of a kinematic (fully driven) run: the constraint
// multipliers, hence the joint reactions and the driver torques, that the
// prescribed motion implies for the bodies' masses and the applied forces.
//
// With the frames at each body's first point and its centre of mass at s_c,
// a_c = a_o + alpha perp(A s_c) - w^2 A s_c, and the generalised inertia
// force is (m a_c, perp(A s_c) . m a_c + J alpha). The accelerations solve
// Phi_q q'' = gamma; the multipliers solve Phi_q^T lambda = Q_applied - Q_inertia.
#pragma once

#include <span>

#include "mechsynth/multibody/integrator/simulator.hpp"

namespace mechsynth::multibody {

/// (rows of r x nc) multipliers; bodies without mass properties count as massless.
Eigen::MatrixXd kinematicMultipliers(const Model& model, std::span<const double> p, const SimulationResult& r);

/// (rows of r x nc) the multipliers of every model row: a kinematic run's
/// from kinematicMultipliers, a dynamic run's its own; where the model has
/// redundant rows, the split of least norm of the same constraint forces
/// (a redundant set's reactions are not unique).
Eigen::MatrixXd modelMultipliers(const Model& model, std::span<const double> p, const SimulationResult& r);

/// What each driver applies to its driven body (rows of r x drivers, in the
/// model's driver order): a torque [force * length] for an angle driver, the
/// force along the joint's axis [force] for a linear one.
/// `lambda` are the multipliers of the run (result.lambda for dynamic analysis).
Eigen::MatrixXd driverTorques(const Model& model, const Eigen::MatrixXd& lambda);

}  // namespace mechsynth::multibody
