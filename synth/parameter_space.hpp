// The parameter sets of a training set: the full grid of the model's
// parameter ranges and steps, or seeded uniform draws inside the ranges.
// Set number i is a pure function of i (mixed radix, or a counter-based
// generator), so shards, threads and resumed runs all see the same sets.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "multibody/model.hpp"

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
  std::string describe() const;

 private:
  bool random_ = false;
  uint64_t seed_ = 0;
  int64_t size_ = 0;
  std::vector<double> lower_, upper_, step_;
  std::vector<int64_t> counts_;
};

/// SplitMix64: a counter-based 64-bit generator (Steele, Lea & Flood 2014).
uint64_t splitmix64(uint64_t x);

}  // namespace mechsynth::synth
