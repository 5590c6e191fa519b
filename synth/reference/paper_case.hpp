// The reference case of Bono, Radicioni & Cinquemani (SPIE 12489, 2023): a
// four-bar O1-A-B-O2 whose six parameters p = (xA, yA, xB, yB, xO2, yO2) [mm]
// are the joint positions at t = 0 (Table 1 ranges), the crank turning
// +30 degrees at constant speed over t in [0, 1] s, and the coupler midpoint
// E sampled at 500 instants.
#pragma once

#include <array>
#include <random>
#include <vector>

#include "mechsynth/multibody/model/model.hpp"

namespace mechsynth::synth {

inline constexpr int kPaperSamples = 500;
inline constexpr std::array<double, 6> kPaperLower{0, 50, 200, 50, 200, 0};
inline constexpr std::array<double, 6> kPaperUpper{140, 190, 340, 190, 340, 90};

/// The reference four-bar as a multibody model (kinematic analysis, DOF 0).
multibody::Model paperFourBar();

/// n parameter sets drawn uniformly in the Table-1 box that the closed form
/// classifies as non-singular (seeded, deterministic).
std::vector<std::array<double, 6>> sampleValidPaperSets(std::mt19937_64& rng, int n);

}  // namespace mechsynth::synth
