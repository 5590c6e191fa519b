#include "synth/simulator_physics.hpp"

namespace mechsynth::synth {

SimulatorPhysics::SimulatorPhysics(const multibody::Model& model, multibody::SimulatorOptions options)
    : model_(model), options_(std::move(options)) {
  options_.sensitivities = true;
  options_.body_sensitivities = false;
  options_.record_bodies = false;  // the loss needs the output point only
}

multibody::Simulator& SimulatorPhysics::simulator() const {
  std::lock_guard<std::mutex> lock(mutex_);
  auto& s = sims_[std::this_thread::get_id()];
  if (!s) s = std::make_unique<multibody::Simulator>(model_, options_);
  return *s;
}

surrogate::PhysicsEvaluation SimulatorPhysics::evaluate(std::span<const double> p) const {
  thread_local multibody::SimulationResult r;
  simulator().run(p, r);
  surrogate::PhysicsEvaluation e;
  if (!r.summary.ok()) {
    e.reason = r.summary.cause;
    return e;
  }
  e.valid = true;
  const Eigen::Index T = r.points.rows(), P = static_cast<Eigen::Index>(r.dpoints.size());
  e.trajectory.resize(2 * T);
  e.jacobian.resize(2 * T, P);
  for (Eigen::Index k = 0; k < T; ++k) {
    e.trajectory(2 * k) = r.points(k, 0);
    e.trajectory(2 * k + 1) = r.points(k, 1);
    for (Eigen::Index j = 0; j < P; ++j) {
      e.jacobian(2 * k, j) = r.dpoints[static_cast<size_t>(j)](k, 0);
      e.jacobian(2 * k + 1, j) = r.dpoints[static_cast<size_t>(j)](k, 1);
    }
  }
  return e;
}

}  // namespace mechsynth::synth
