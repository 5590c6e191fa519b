// The surrogate's physics term implemented with the multibody simulator
// (IDAS with forward sensitivities): one Simulator per calling thread.
#pragma once

#include <map>
#include <memory>
#include <mutex>
#include <thread>

#include "mechsynth/multibody/integrator/simulator.hpp"
#include "mechsynth/surrogate/physics_term.hpp"

namespace mechsynth::synth {

class SimulatorPhysics final : public surrogate::PhysicsTerm {
 public:
  /// `model` must outlive this; its first output point is the trajectory.
  SimulatorPhysics(const multibody::Model& model, multibody::SimulatorOptions options = {});
  using surrogate::PhysicsTerm::evaluate;
  void evaluate(std::span<const double> parameters, surrogate::PhysicsEvaluation& out) const override;

 private:
  multibody::Simulator& simulator() const;
  const multibody::Model& model_;
  multibody::SimulatorOptions options_;
  mutable std::mutex mutex_;
  mutable std::map<std::thread::id, std::unique_ptr<multibody::Simulator>> sims_;
};

}  // namespace mechsynth::synth
