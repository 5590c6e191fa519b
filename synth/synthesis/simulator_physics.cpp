#include "mechsynth/synth/synthesis/simulator_physics.hpp"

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

void SimulatorPhysics::evaluate(std::span<const double> p, surrogate::PhysicsEvaluation& e) const {
  thread_local multibody::SimulationResult r;
  simulator().run(p, r);
  e.valid = r.summary.ok();
  e.reason.clear();
  if (!e.valid) {
    e.reason = r.summary.cause;
    return;
  }
  const Eigen::Index T = r.points.rows(), P = static_cast<Eigen::Index>(r.dpoints.size());
  e.trajectory.resize(2 * T);
  e.jacobian.resize(2 * T, P);
  for (Eigen::Index k = 0; k < T; ++k) {
    e.trajectory(2 * k) = r.points(k, 0);
    e.trajectory(2 * k + 1) = r.points(k, 1);
  }
  for (Eigen::Index j = 0; j < P; ++j) {  // column by column: contiguous writes
    const auto d = r.dpoints[static_cast<size_t>(j)];
    double* col = e.jacobian.col(j).data();
    for (Eigen::Index k = 0; k < T; ++k) {
      col[2 * k] = d(k, 0);
      col[2 * k + 1] = d(k, 1);
    }
  }
}

}  // namespace mechsynth::synth
