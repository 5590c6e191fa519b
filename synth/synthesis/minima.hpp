// The minima a search's descents end at, kept distinct: what `synth
// --solutions N` lists, and what tells an inexact target's search it may
// stop (two descents from different starts ending at the best objective).
#pragma once

#include <span>
#include <vector>

namespace mechsynth::synth {

class Minima {
 public:
  struct Entry {
    std::vector<double> x;  ///< every design variable (a path's instants too)
    double objective = 0;
    int descents = 1;       ///< descents that ended here
    bool stationary = false;
  };
  /// lower, upper: the box of the first `compared` variables, in which two
  /// ends closer than `distinct` (a share of each range, largest over the
  /// variables) are one design.
  Minima(std::span<const double> lower, std::span<const double> upper, size_t compared, double distinct = 0.02);
  /// A descent's end; where it is one already kept, that one counts it and keeps the better.
  void add(const std::vector<double>& x, double objective, bool stationary);
  /// True when two stationary descents have ended within `agree` (relative)
  /// of the best objective: the same design, or one of equal fit (a cognate).
  bool bestAgreed(double agree = 1e-6) const;
  /// The n best, best first.
  std::vector<Entry> best(size_t n) const;
  size_t size() const { return kept_.size(); }

 private:
  std::vector<double> lower_, width_;
  double distinct_;
  std::vector<Entry> kept_;
  std::vector<double> stationary_;  // every stationary end's objective
};

}  // namespace mechsynth::synth
