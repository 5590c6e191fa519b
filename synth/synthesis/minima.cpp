#include "mechsynth/synth/synthesis/minima.hpp"

#include <algorithm>
#include <cmath>

namespace mechsynth::synth {

Minima::Minima(std::span<const double> lower, std::span<const double> upper, size_t compared, double distinct)
    : distinct_(distinct) {
  for (size_t k = 0; k < compared; ++k) lower_.push_back(lower[k]), width_.push_back(upper[k] - lower[k]);
}

void Minima::add(const std::vector<double>& x, double objective, bool stationary, bool blind) {
  if (stationary) stationary_.emplace_back(objective, blind);
  for (Entry& e : kept_) {
    double far = 0;
    for (size_t k = 0; k < width_.size(); ++k) far = std::max(far, std::abs(e.x[k] - x[k]) / width_[k]);
    if (far > distinct_) continue;
    ++e.descents;
    if (objective < e.objective) e.x = x, e.objective = objective;
    e.stationary = e.stationary || stationary;
    return;
  }
  kept_.push_back({x, objective, 1, stationary});
}

bool Minima::bestAgreed(double agree) const {
  if (kept_.empty()) return false;
  double best = kept_.front().objective;
  for (const Entry& e : kept_) best = std::min(best, e.objective);
  int near = 0, blind = 0;
  for (const auto& [v, b] : stationary_)
    if (v <= best + agree * best) ++near, blind += b;
  return near >= 2 && blind >= 1;
}

size_t Minima::countAtMost(double v) const {
  return static_cast<size_t>(std::count_if(kept_.begin(), kept_.end(), [v](const Entry& e) { return e.objective <= v; }));
}

std::vector<Minima::Entry> Minima::best(size_t n) const {
  std::vector<Entry> v = kept_;
  std::stable_sort(v.begin(), v.end(), [](const Entry& a, const Entry& b) { return a.objective < b.objective; });
  if (v.size() > n) v.resize(n);
  return v;
}

}  // namespace mechsynth::synth
