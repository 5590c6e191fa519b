#include "multibody/analysis/energy.hpp"

#include <cmath>
#include <stdexcept>

#include "multibody/dae/forces.hpp"

namespace mechsynth::multibody {

EnergyBalance energyBalance(const Model& m, std::span<const double> p, const SimulationResult& r) {
  if (m.analysis() != Analysis::Dynamic) throw std::invalid_argument("energy balance needs a dynamic analysis");
  const Geometry g = computeGeometry(m, p, {});
  const Forces f(m);
  EnergyBalance e;
  const Eigen::VectorXd q0 = r.q.row(0).transpose();
  for (Eigen::Index k = 0; k < r.t.size(); ++k) {
    const Eigen::VectorXd q = r.q.row(k).transpose(), v = r.v.row(k).transpose();
    const double T = f.kineticEnergy(v.data());
    double E = T + f.potentialEnergy(g.value, q.data());
    E -= f.torqueWork(q0.data(), q.data());
    if (k == 0) e.initial = E;
    e.max_drift = std::max(e.max_drift, std::abs(E - e.initial));
    e.max_kinetic = std::max(e.max_kinetic, T);
  }
  return e;
}

}  // namespace mechsynth::multibody
