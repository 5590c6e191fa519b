// What the trainer learns from: trajectories (steps x 2 floats, x then y)
// and the parameters that made them (physical units). Datasets on disk
// (synth::DatasetReader) and sets held in memory both provide it.
#pragma once

#include <cstdint>
#include <vector>

namespace mechsynth::surrogate {

class TrainingData {
 public:
  virtual ~TrainingData() = default;
  virtual int64_t size() const = 0;
  virtual int64_t trajectoryFloats() const = 0;  ///< per sample
  virtual const float* trajectory(int64_t i) const = 0;
  virtual const double* params(int64_t i) const = 0;
};

/// Samples held in memory (benchmarks, tests, small studies).
class MemoryTrainingData final : public TrainingData {
 public:
  MemoryTrainingData(int64_t trajectory_floats, int parameters) : floats_(trajectory_floats), params_(parameters) {}
  void add(const float* trajectory, const double* params) {
    t_.insert(t_.end(), trajectory, trajectory + floats_);
    p_.insert(p_.end(), params, params + params_);
  }
  int64_t size() const override { return static_cast<int64_t>(p_.size()) / params_; }
  int64_t trajectoryFloats() const override { return floats_; }
  const float* trajectory(int64_t i) const override { return t_.data() + i * floats_; }
  const double* params(int64_t i) const override { return p_.data() + i * params_; }

 private:
  int64_t floats_;
  int params_;
  std::vector<float> t_;
  std::vector<double> p_;
};

}  // namespace mechsynth::surrogate
