// The work-energy balance of a dynamic run: kinetic + potential (gravity,
// springs, world-fixed point forces) energy, minus the work of the constant
// torques, plus the energy the dampers dissipated (less the work of
// body-fixed point forces), integrated over the output samples, is constant:
// a conservation check of the integration.
#pragma once

#include <span>

#include "mechsynth/multibody/integrator/simulator.hpp"

namespace mechsynth::multibody {

struct EnergyBalance {
  double initial = 0.0;      ///< E(t0)
  double max_drift = 0.0;    ///< max |E(t) - E(t0)|
  double max_kinetic = 0.0;  ///< the scale the drift is measured against
  double dissipated = 0.0;   ///< the energy the dampers took out (less body-fixed forces' work) by the end
  /// Per output sample: kinetic energy; potential energy less the constant
  /// torques' work since t0; the energy the dampers took out by then (less
  /// body-fixed forces' work). Their sum is E(t), constant up to the drift.
  Eigen::VectorXd kinetic, potential, lost;
  double relative() const { return max_kinetic > 0 ? max_drift / max_kinetic : 0.0; }
};

/// Over the output rows of a dynamic run (centroidal frames).
EnergyBalance energyBalance(const Model& model, std::span<const double> p, const SimulationResult& r);

}  // namespace mechsynth::multibody
