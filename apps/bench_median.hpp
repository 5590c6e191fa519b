// The benchmarks' median: the upper middle value (an element of the
// timings, never an average of two), of a copy.
#pragma once

#include <algorithm>
#include <vector>

namespace mechsynth::apps {

inline double benchMedian(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace mechsynth::apps
