#include "mechsynth/multibody/dae/forces.hpp"

namespace mechsynth::multibody {

Forces::Forces(const Model& model) : nq_(model.nq()) {
  const auto& bodies = model.bodies();
  for (size_t b = 1; b < bodies.size(); ++b)
    if (bodies[b].mass) weights_.emplace_back(model, static_cast<int>(b - 1));
  for (size_t k = 0; k < model.torques().size(); ++k) torques_.emplace_back(model, model.torques()[k], static_cast<int>(k));
  for (size_t k = 0; k < model.forces().size(); ++k)
    point_forces_.emplace_back(model, model.forces()[k], static_cast<int>(k));
  for (size_t k = 0; k < model.springs().size(); ++k) springs_.emplace_back(model, model.springs()[k], static_cast<int>(k));
}

void Forces::addQ_p(const Geometry& g, const double* q, const double* v, int k, double* out) const {
  for (const auto& w : weights_) w.addQ_p(g, k, out);
  for (const auto& t : torques_) t.addQ_p(g, k, out);
  for (const auto& f : point_forces_) f.addQ_p(g, q, k, out);
  for (const auto& s : springs_) s.addQ_p(g, q, v, k, out);
}

double Forces::kineticEnergy(const GeometryT<double>& g, const double* v) const {
  double T = 0.0;
  for (int k = 0; k < nq_; ++k) T += 0.5 * g.mass(k) * v[k] * v[k];
  return T;
}

double Forces::potentialEnergy(const GeometryT<double>& g, const double* q) const {
  double V = 0.0;
  for (const auto& w : weights_) w.addPotentialEnergy(g, q, V);
  for (const auto& s : springs_) V += s.potentialEnergy(g, q);
  for (const auto& f : point_forces_) V += f.potentialEnergy(g, q);
  return V;
}

double Forces::torqueWork(const GeometryT<double>& g, const double* q0, const double* q) const {
  double W = 0.0;
  for (const auto& t : torques_) W += t.work(g, q0, q);
  return W;
}

double Forces::nonConservativeLoss(const GeometryT<double>& g, const double* q, const double* v) const {
  double P = 0.0;
  for (const auto& s : springs_) P += s.dissipatedPower(g, q, v);
  for (const auto& f : point_forces_)
    if (f.in_body) P -= f.power(g, q, v);
  return P;
}

}  // namespace mechsynth::multibody
