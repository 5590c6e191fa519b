#include "mechsynth/synth/dataset/parameter_space.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace mechsynth::synth {

uint64_t splitmix64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

ParameterSpace ParameterSpace::grid(const multibody::Model& model) {
  ParameterSpace s;
  s.size_ = 1;
  for (const auto& q : model.parameters()) {
    s.lower_.push_back(q.step > 0 ? q.lower : q.nominal);
    s.upper_.push_back(q.upper);
    s.step_.push_back(q.step);
    const double levels = q.step > 0 ? std::floor((q.upper - q.lower) / q.step + 1e-9) + 1 : 1;
    // Compared as a double first: a cast of a count beyond int64 is undefined.
    if (!(levels < 0x1p62)) throw std::invalid_argument("the grid has more than 2^63 sets");
    const auto n = static_cast<int64_t>(levels);
    s.counts_.push_back(n);
    if (s.size_ > std::numeric_limits<int64_t>::max() / n) throw std::invalid_argument("the grid has more than 2^63 sets");
    s.size_ *= n;
  }
  while ((int64_t{1} << (2 * s.half_bits_)) < s.size_) ++s.half_bits_;
  return s;
}

int64_t ParameterSpace::shuffled(int64_t i) const {
  if (random_ || size_ <= 1) return i;
  const int k = half_bits_;
  const uint64_t mask = (uint64_t{1} << k) - 1;
  uint64_t x = static_cast<uint64_t>(i);
  do {  // cycle-walking: a permutation of [0, 4^k) restricted to [0, size)
    uint64_t L = x >> k, R = x & mask;
    for (uint64_t round = 0; round < 4; ++round) {
      const uint64_t F = splitmix64(R ^ (round << 56) ^ 0x6a09e667f3bcc909ULL) & mask;
      const uint64_t next = L ^ F;
      L = R;
      R = next;
    }
    x = (L << k) | R;
  } while (x >= static_cast<uint64_t>(size_));
  return static_cast<int64_t>(x);
}

ParameterSpace ParameterSpace::random(const multibody::Model& model, int64_t n, uint64_t seed) {
  if (n < 0) throw std::invalid_argument("negative number of random sets");
  ParameterSpace s;
  s.random_ = true;
  s.seed_ = seed;
  s.size_ = n;
  for (const auto& q : model.parameters()) {
    s.lower_.push_back(q.lower);
    s.upper_.push_back(q.upper);
    s.step_.push_back(0.0);
  }
  return s;
}

void ParameterSpace::at(int64_t index, double* p) const {
  const size_t d = lower_.size();
  if (random_) {
    for (size_t k = 0; k < d; ++k) {
      const uint64_t r = splitmix64(seed_ * 0x2545f4914f6cdd1dULL ^ (static_cast<uint64_t>(index) * d + k));
      const double u = static_cast<double>(r >> 11) * 0x1.0p-53;  // [0, 1)
      p[k] = lower_[k] + (upper_[k] - lower_[k]) * u;
    }
    return;
  }
  int64_t rest = index;
  for (size_t k = d; k-- > 0;) {
    const int64_t i = rest % counts_[k];
    rest /= counts_[k];
    p[k] = counts_[k] == 1 ? lower_[k] : std::min(upper_[k], lower_[k] + static_cast<double>(i) * step_[k]);
  }
}

std::string ParameterSpace::describe() const {
  if (random_) return std::to_string(size_) + " uniform random sets (seed " + std::to_string(seed_) + ")";
  std::string s = "grid of " + std::to_string(size_) + " sets (";
  for (size_t k = 0; k < counts_.size(); ++k) s += (k ? " x " : "") + std::to_string(counts_[k]);
  return s + ")";
}

}  // namespace mechsynth::synth
