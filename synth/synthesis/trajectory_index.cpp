#include "mechsynth/synth/synthesis/trajectory_index.hpp"

#include <algorithm>
#include <limits>
#include <queue>
#include <stdexcept>
#include <utility>

namespace mechsynth::synth {

TrajectoryIndex::TrajectoryIndex(const surrogate::TrainingData& data, std::vector<std::string> names)
    : data_(data), names_(std::move(names)) {
  if (data_.size() == 0) throw std::invalid_argument("a trajectory index needs at least one set");
}

std::vector<std::vector<double>> TrajectoryIndex::nearest(const float* trajectory, int k) const {
  const int64_t F = data_.trajectoryFloats(), N = data_.size();
  const auto K = static_cast<size_t>(std::clamp<int64_t>(k, 1, N));
  // the K best so far, worst on top; a set's sum stops once it passes the worst
  std::priority_queue<std::pair<double, int64_t>> best;
  for (int64_t i = 0; i < N; ++i) {
    const float* t = data_.trajectory(i);
    const double bound = best.size() == K ? best.top().first : std::numeric_limits<double>::infinity();
    double d = 0;
    for (int64_t j = 0; j < F && d < bound; j += 2) {
      const double dx = static_cast<double>(t[j]) - trajectory[j], dy = static_cast<double>(t[j + 1]) - trajectory[j + 1];
      d += dx * dx + dy * dy;
    }
    if (d >= bound) continue;
    if (best.size() == K) best.pop();
    best.emplace(d, i);
  }
  std::vector<std::vector<double>> out(best.size());
  for (size_t r = best.size(); r-- > 0; best.pop()) {
    const double* p = data_.params(best.top().second);
    out[r].assign(p, p + names_.size());
  }
  return out;
}

}  // namespace mechsynth::synth
