// The benchmarks' training data: valid sets of the paper's four-bar drawn
// from a seed and simulated into memory, no dataset folder needed.
#pragma once

#include <cstdint>
#include <random>

#include "mechsynth/multibody/integrator/simulator.hpp"
#include "mechsynth/surrogate/model_file.hpp"
#include "mechsynth/surrogate/training_data.hpp"
#include "mechsynth/synth/reference/paper_case.hpp"

namespace mechsynth::apps {

inline surrogate::MemoryTrainingData paperTrainingData(int samples, uint64_t seed) {
  const multibody::Model model = synth::paperFourBar();
  std::mt19937_64 rng(seed);
  const auto sets = synth::sampleValidPaperSets(rng, samples);
  multibody::Simulator sim(model, {});
  multibody::SimulationResult r;
  surrogate::MemoryTrainingData data(2 * synth::kPaperSamples, 6);
  std::vector<float> traj(2 * synth::kPaperSamples);
  for (const auto& p : sets) {
    sim.run(p, r);
    if (!r.summary.ok()) continue;
    for (int k = 0; k < synth::kPaperSamples; ++k)
      traj[2 * k] = static_cast<float>(r.points(k, 0)), traj[2 * k + 1] = static_cast<float>(r.points(k, 1));
    data.add(traj.data(), p.data());
  }
  return data;
}

/// An untrained network of the paper's four-bar (its names and ranges).
inline surrogate::SurrogateModel paperSurrogate() {
  surrogate::SurrogateModel m;
  m.names = {"xA", "yA", "xB", "yB", "xO2", "yO2"};
  m.lower.assign(synth::kPaperLower.begin(), synth::kPaperLower.end());
  m.upper.assign(synth::kPaperUpper.begin(), synth::kPaperUpper.end());
  return m;
}

}  // namespace mechsynth::apps
