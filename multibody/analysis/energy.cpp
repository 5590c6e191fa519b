#include "mechsynth/multibody/analysis/energy.hpp"

#include <cmath>
#include <stdexcept>

#include "mechsynth/multibody/dae/forces.hpp"

namespace mechsynth::multibody {

EnergyBalance energyBalance(const Model& m, std::span<const double> p, const SimulationResult& r) {
  if (m.analysis() != Analysis::Dynamic) throw std::invalid_argument("energy balance needs a dynamic analysis");
  const Geometry g = computeGeometry(m, p, {});
  const Forces f(m);
  EnergyBalance e;
  const Eigen::VectorXd q0 = r.q.row(0).transpose();
  // The energy the dampers took out (and body-fixed forces put in) since t0,
  // by Simpson's rule on the output samples (pairs of intervals; a last odd
  // one by the trapezoid on its two ends and the midpoint's cubic estimate).
  const Eigen::Index n = r.t.size();
  Eigen::VectorXd loss(n);
  for (Eigen::Index k = 0; k < n; ++k) {
    const Eigen::VectorXd q = r.q.row(k).transpose(), v = r.v.row(k).transpose();
    loss(k) = f.nonConservativeLoss(g.value, q.data(), v.data());
  }
  Eigen::VectorXd lost = Eigen::VectorXd::Zero(n);
  for (Eigen::Index k = 2; k < n; k += 2) {
    const double h = r.t(k) - r.t(k - 2);  // equal steps: output instants are uniform
    lost(k - 1) = lost(k - 2) + (r.t(k - 1) - r.t(k - 2)) / 12.0 * (5 * loss(k - 2) + 8 * loss(k - 1) - loss(k));
    lost(k) = lost(k - 2) + h / 6.0 * (loss(k - 2) + 4 * loss(k - 1) + loss(k));
  }
  if (n % 2 == 0 && n >= 3) {
    const Eigen::Index k = n - 1;  // the last interval, from the parabola through the last three samples
    lost(k) = lost(k - 1) + (r.t(k) - r.t(k - 1)) / 12.0 * (-loss(k - 2) + 8 * loss(k - 1) + 5 * loss(k));
  } else if (n == 2) {
    lost(1) = 0.5 * (r.t(1) - r.t(0)) * (loss(0) + loss(1));
  }
  if (n > 0) e.dissipated = lost(n - 1);
  e.kinetic.resize(n), e.potential.resize(n), e.lost = lost;
  for (Eigen::Index k = 0; k < r.t.size(); ++k) {
    const Eigen::VectorXd q = r.q.row(k).transpose(), v = r.v.row(k).transpose();
    const double T = f.kineticEnergy(g.value, v.data());
    const double V = f.potentialEnergy(g.value, q.data()), W = f.torqueWork(g.value, q0.data(), q.data());
    e.kinetic(k) = T, e.potential(k) = V - W;
    const double E = T + V + lost(k) - W;  // summed in this order since the balance was first measured
    if (k == 0) e.initial = E;
    e.max_drift = std::max(e.max_drift, std::abs(E - e.initial));
    e.max_kinetic = std::max(e.max_kinetic, T);
  }
  return e;
}

}  // namespace mechsynth::multibody
