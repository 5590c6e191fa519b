// The nearest-neighbour inverse of a timed target: a training set itself
// (a dataset folder of `mechsynth dataset`), each set filed under its
// trajectory at the model's sample instants; a query's candidates are the
// sets whose trajectories lie nearest the target's samples (squared
// distance summed over the instants). The baseline every inverse network
// is measured against: it interpolates nothing, and learns nothing.
#pragma once

#include <string>
#include <vector>

#include "mechsynth/surrogate/training_data.hpp"

namespace mechsynth::synth {

class TrajectoryIndex {
 public:
  /// `data` must outlive the index; `names` are its parameters, in its order.
  TrajectoryIndex(const surrogate::TrainingData& data, std::vector<std::string> names);
  /// The k sets nearest the trajectory (samples x 2 floats, as the data's), nearest first.
  std::vector<std::vector<double>> nearest(const float* trajectory, int k) const;
  const std::vector<std::string>& names() const { return names_; }
  int64_t samples() const { return data_.trajectoryFloats() / 2; }
  int64_t size() const { return data_.size(); }

 private:
  const surrogate::TrainingData& data_;
  std::vector<std::string> names_;
};

}  // namespace mechsynth::synth
