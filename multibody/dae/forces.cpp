#include "multibody/dae/forces.hpp"

namespace mechsynth::multibody {

Forces::Forces(const Model& model)
    : nq_(model.nq()),
      mass_(Eigen::VectorXd::Zero(model.nq())),
      gravity_(Eigen::VectorXd::Zero(model.nq())),
      torque_(Eigen::VectorXd::Zero(model.nq())) {
  const auto& bodies = model.bodies();
  for (size_t b = 1; b < bodies.size(); ++b) {
    if (!bodies[b].mass) continue;
    const double m = bodies[b].mass->mass;
    mass_.segment(static_cast<Eigen::Index>(3 * (b - 1)), 3) << m, m, bodies[b].mass->inertia;
    weights_.emplace_back(static_cast<int>(b - 1), m, model.gravity());
  }
  for (const auto& t : model.torques()) torques_.emplace_back(t);
  for (size_t k = 0; k < model.springs().size(); ++k) springs_.emplace_back(model, model.springs()[k], static_cast<int>(k));
  for (const auto& w : weights_) w.addQ(gravity_.data());
  for (const auto& t : torques_) t.addQ(torque_.data());
}

void Forces::addQ_p(const Geometry& g, const double* q, const double* v, int k, double* out) const {
  for (const auto& s : springs_) s.addQ_p(g, q, v, k, out);
}

double Forces::kineticEnergy(const double* v) const {
  double T = 0.0;
  for (int k = 0; k < nq_; ++k) T += 0.5 * mass_(k) * v[k] * v[k];
  return T;
}

double Forces::potentialEnergy(const GeometryT<double>& g, const double* q) const {
  double V = 0.0;
  for (const auto& w : weights_) w.addPotentialEnergy(q, V);
  for (const auto& s : springs_) V += s.potentialEnergy(g, q);
  return V;
}

double Forces::torqueWork(const double* q0, const double* q) const {
  double W = 0.0;
  for (const auto& t : torques_) W += t.work(q0, q);
  return W;
}

}  // namespace mechsynth::multibody
