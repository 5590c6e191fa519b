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
  /// A descent's end; where it is one already kept, that one counts it and
  /// keeps the better. `blind`: the descent started from a design drawn
  /// without regard to the target (a uniform draw in the box), not from a
  /// network's estimate or around one.
  void add(const std::vector<double>& x, double objective, bool stationary, bool blind = true);
  /// True when two stationary descents, at least one of them blind, have
  /// ended within `agree` (relative) of the best objective: the same design,
  /// or one of equal fit (a cognate). Descents from around one estimate
  /// share its basin, so they agree on a local minimum as readily as on the
  /// global one (4 of 10 noisy paths stopped 7-66 % above the optimum so).
  bool bestAgreed(double agree = 1e-6) const;
  /// How many kept designs have an objective of at most v.
  size_t countAtMost(double v) const;
  /// The n best, best first.
  std::vector<Entry> best(size_t n) const;
  size_t size() const { return kept_.size(); }

 private:
  std::vector<double> lower_, width_;
  double distinct_;
  std::vector<Entry> kept_;
  std::vector<std::pair<double, bool>> stationary_;  // every stationary end's objective, and whether it was blind
};

}  // namespace mechsynth::synth
