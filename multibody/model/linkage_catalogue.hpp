// Linkage families written as linkage text, of any size: what benchmarks and
// tests scale the engine with, and a starting point for users' own files.
#pragma once

#include <string>

namespace mechsynth::multibody {

/// A chain of n parallelogram four-bars (n >= 1): ground pivots 100 mm
/// apart, rockers carrying 100 mm couplers at 50 mm and 30 mm alternately,
/// the first rocker swinging +-20 deg about 80 deg once per second. Every
/// rocker turns with the first, so the output point, the last coupler's end,
/// is at (100 n + d cos a, d sin a), a = 80 + 20 sin(360 t) deg, d = 50 for
/// odd n and 30 for even n. 101 samples over one second.
std::string parallelogramChain(int n);

}  // namespace mechsynth::multibody
