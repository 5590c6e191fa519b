// The parameter sets of a training set: the full grid of the model's
// parameter ranges and steps, or seeded uniform draws inside the ranges.
// Set number i is a pure function of i (mixed radix, or a counter-based
// generator), so shards, threads and resumed runs all see the same sets.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "mechsynth/multibody/model/model.hpp"

namespace mechsynth::synth {

class ParameterSpace {
 public:
  /// Every combination of lower + k * step (k = 0 .. round((upper - lower) / step));
  /// the last parameter varies fastest. A parameter without a step stays at its nominal value.
  static ParameterSpace grid(const multibody::Model& model);
  /// n uniform draws in the ranges from `seed`.
  static ParameterSpace random(const multibody::Model& model, int64_t n, uint64_t seed);

  int64_t size() const { return size_; }
  int dimension() const { return static_cast<int>(lower_.size()); }
  /// p (dimension values) = set number `index`.
  void at(int64_t index, double* p) const;
  /// The set number at position i of the order shards are cut from. For a
  /// grid it is a fixed pseudo-random permutation (a 4-round Feistel network
  /// on the next power of four, cycle-walking into [0, size)), so that any
  /// shard "K mod M" is an unbiased sample of the whole grid instead of
  /// aliasing with its strides; random draws keep i.
  int64_t shuffled(int64_t i) const;
  std::string describe() const;

 private:
  bool random_ = false;
  uint64_t seed_ = 0;
  int64_t size_ = 0;
  std::vector<double> lower_, upper_, step_;
  std::vector<int64_t> counts_;
  int half_bits_ = 0;  // the Feistel network permutes [0, 4^half_bits)
};

/// SplitMix64: a counter-based 64-bit generator (Steele, Lea & Flood 2014).
uint64_t splitmix64(uint64_t x);

}  // namespace mechsynth::synth
