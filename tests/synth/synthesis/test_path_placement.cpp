// Matching a path with a curve and placing a design (path_alignment.hpp,
// placement.hpp): the closed-form similarity recovers known ones; the
// ordered match finds known samples; the alignment recovers a similarity
// applied to points of a curve without symmetry; the placement of the
// nine-variable four-bar is found (x0, y0; th0; the six lengths) at seeded
// random designs and a placed design's simulated curve is the moved one;
// a design without its pivot among the variables has none.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "mechsynth/multibody/format/linkage_format.hpp"
#include "mechsynth/synth/synthesis/path_alignment.hpp"
#include "mechsynth/synth/synthesis/placement.hpp"
#include "mechsynth/synth/synthesis/synthesis.hpp"

using namespace mechsynth;

namespace {

const std::string kNineBar = std::string(MECHSYNTH_SOURCE_DIR) + "/examples/classical/fourbar9.linkage";

// A closed curve with no symmetry, S samples over one turn (the last the first again).
Eigen::MatrixXd lopsided(int S) {
  Eigen::MatrixXd c(S, 2);
  for (int s = 0; s < S; ++s) {
    const double a = 2.0 * std::numbers::pi * s / (S - 1);
    c(s, 0) = 10.0 * std::cos(a) + 3.0 * std::cos(2.0 * a) + 0.5;
    c(s, 1) = 7.0 * std::sin(a) + 2.0 * std::sin(3.0 * a) - 1.0 * std::cos(a);
  }
  return c;
}

synth::Similarity randomSimilarity(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  return {std::exp(0.7 * u(rng)), 3.0 * u(rng), Eigen::Vector2d(20.0 * u(rng), 20.0 * u(rng))};
}

}  // namespace

TEST_CASE("the closed-form similarity recovers a known one from 12 random point pairs (20 seeds, each freedom)") {
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> n(0.0, 10.0);
    Eigen::MatrixXd src(12, 2), dst(12, 2);
    for (int i = 0; i < 12; ++i) src(i, 0) = n(rng), src(i, 1) = n(rng);
    synth::Similarity T = randomSimilarity(rng);
    for (const synth::PlacementFreedom f : {synth::PlacementFreedom{true, false, false}, synth::PlacementFreedom{true, true, false},
                                            synth::PlacementFreedom{true, true, true}}) {
      synth::Similarity truth = T;
      if (!f.rotate) truth.angle = 0.0;
      if (!f.scale) truth.scale = 1.0;
      for (int i = 0; i < 12; ++i) dst.row(i) = truth(src.row(i).transpose()).transpose();
      const synth::Similarity fit = synth::fitSimilarity(src, dst, f);
      CHECK(fit.scale == doctest::Approx(truth.scale).epsilon(1e-12));
      CHECK(std::remainder(fit.angle - truth.angle, 2.0 * std::numbers::pi) == doctest::Approx(0.0).epsilon(1e-12));
      CHECK((fit.shift - truth.shift).norm() < 1e-10);
    }
    // bounds on the scale hold it
    for (int i = 0; i < 12; ++i) dst.row(i) = T(src.row(i).transpose()).transpose();
    synth::PlacementFreedom capped{true, true, true};
    capped.max_scale = 0.9 * T.scale;
    CHECK(synth::fitSimilarity(src, dst, capped).scale == doctest::Approx(0.9 * T.scale).epsilon(1e-12));
  }
}

TEST_CASE("the ordered match finds the samples of points on the curve, from any starting place around it (20 seeds)") {
  const Eigen::MatrixXd curve = lopsided(361);
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    std::mt19937_64 rng(seed);
    std::uniform_int_distribution<int> pick(0, 359);
    std::vector<int> at;
    for (int i = 0; i < 8; ++i) at.push_back(pick(rng));
    std::sort(at.begin(), at.end());
    at.erase(std::unique(at.begin(), at.end()), at.end());
    std::rotate(at.begin(), at.begin() + static_cast<long>(seed % at.size()), at.end());  // the first point anywhere
    std::vector<double> x, y;
    for (int s : at) x.push_back(curve(s, 0) + 1e-7), y.push_back(curve(s, 1) - 1e-7);
    const synth::PathMatch m = synth::orderedMatch(curve, x, y);
    for (size_t i = 0; i < at.size(); ++i) {
      CHECK(m.sample[i] == at[i]);
      CHECK(m.wrapped[i] == (at[i] < at[0]));
    }
    CHECK(m.cost == doctest::Approx(2e-14 * static_cast<double>(at.size())).epsilon(1e-6));
  }
}

// The alignment is a screen's (an ordered iterative closest point from
// start guesses): near, not exact. Measured over these 40 cases: 10 points
// spread over the closed curve, all 20 within 6.7e-4 in scale; over a third
// of it (sliding along the curve and the scale are weakly held) 10 of 20
// within 5 %, the worst 68 % off. The bounds: 3x the closed worst, 8 of 20.
TEST_CASE("the alignment comes near a similarity applied to 10 points of a curve, and often over a third of it (40 seeds)") {
  const Eigen::MatrixXd curve = lopsided(721);
  double worst_closed = 0.0;
  int near_partial = 0;
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    std::mt19937_64 rng(seed);
    const synth::Similarity T = randomSimilarity(rng);
    const bool closed = seed % 2 == 1;
    std::uniform_real_distribution<double> u(0.0, closed ? 1.0 : 0.35);
    std::vector<double> share;
    for (int i = 0; i < 10; ++i) share.push_back(u(rng));
    std::sort(share.begin(), share.end());
    const int start = static_cast<int>(seed * 37 % 720);
    std::vector<double> x, y;
    for (double sh : share) {
      const Eigen::Vector2d p = T(curve.row((start + static_cast<int>(std::lround(sh * 720))) % 720).transpose());
      x.push_back(p.x()), y.push_back(p.y());
    }
    const synth::PathAlignment a = synth::alignPath(curve, x, y, {true, true, true});
    const double e = std::abs(a.placement.scale / T.scale - 1.0);
    const double turn = std::abs(std::remainder(a.placement.angle - T.angle, 2.0 * std::numbers::pi));
    if (!closed) {
      near_partial += e < 0.05;
      continue;
    }
    INFO("seed " << seed);
    worst_closed = std::max(worst_closed, e);
    CHECK(e < 2e-3);
    CHECK(turn < 2e-3);
    CHECK((a.placement.shift - T.shift).norm() < 0.1);
  }
  MESSAGE("worst scale error over the closed curve " << worst_closed << "; over a third of it within 5 %: " << near_partial << " of 20");
  CHECK(near_partial >= 8);
}

TEST_CASE("the nine-variable four-bar's placement: x0, y0 shift it, th0 turns it, the six lengths scale it, and a placed design's curve is the moved curve") {
  const multibody::Model m = multibody::loadLinkage(kNineBar);
  const synth::DesignSpace d = synth::DesignSpace::all(m);
  synth::TargetPoints path;  // any untimed target: the objective's curves
  path.timed = false;
  path.x = {0.0, 1.0, 2.0}, path.y = {0.0, 1.0, 0.0};
  synth::TrajectoryObjective f(m, d, path);
  const std::span<const double> lower(d.lower.data(), 9), upper(d.upper.data(), 9);
  const synth::CurveOf curveOf = [&f](std::span<const double> x, Eigen::MatrixXd& c) { return f.curve(x, c); };
  int checked = 0;
  for (std::uint64_t seed = 1; checked < 8; ++seed) {
    std::mt19937_64 rng(seed);
    std::vector<double> x(9);
    for (size_t i = 0; i < 9; ++i) x[i] = std::uniform_real_distribution<double>(lower[i], upper[i])(rng);
    Eigen::MatrixXd c;
    if (!f.curve(x, c)) continue;
    ++checked;
    const synth::Placement pl = synth::detectPlacement(m, d.index, d.full(x), curveOf, x);
    CHECK(pl.shift_x == m.findParameter("x0")->value);
    CHECK(pl.shift_y == m.findParameter("y0")->value);
    CHECK(pl.angle == m.findParameter("th0")->value);
    CHECK(pl.scaled == std::vector<int>{0, 1, 2, 3, 4, 5});
    // a similarity the box allows: turned, scaled by 0.9, shifted by 1 mm
    const synth::Similarity T{0.9, 1.3, Eigen::Vector2d(1.0, -1.0)};
    const auto y = synth::place(pl, x, c, T, curveOf, lower, upper);
    if (!y) continue;  // the shift left the box
    Eigen::MatrixXd moved;
    REQUIRE(f.curve(*y, moved));
    double worst = 0.0;
    for (Eigen::Index s = 0; s < c.rows(); ++s) worst = std::max(worst, (moved.row(s).transpose() - T(c.row(s).transpose())).norm());
    CHECK(worst < 1e-7);
    CHECK((*y)[6] >= lower[6]);
    CHECK((*y)[6] <= upper[6]);  // the angle moved by whole turns into its range
  }
  // without x0 and y0 among the variables nothing moves the whole curve
  synth::DesignSpace lengths;
  lengths.base = m.nominal();
  for (const char* v : {"r1", "r2", "r3", "r4", "rcx", "rcy", "th0"}) {
    const auto k = static_cast<size_t>(m.findParameter(v)->value);
    lengths.index.push_back(static_cast<int>(k)), lengths.lower.push_back(d.lower[k]), lengths.upper.push_back(d.upper[k]);
  }
  synth::TrajectoryObjective g(m, lengths, path);
  const std::vector<double> all = m.nominal();
  const std::vector<double> nominal(all.begin(), all.begin() + 7);
  const synth::Placement none = g.placement(nominal);
  CHECK_FALSE(none.freedom().any());
}

TEST_CASE("Chamfer distance: 0 for a shape moved, turned and scaled, symmetric, and no reflection (10 seeds)" * doctest::test_suite("slow")) {
  const Eigen::MatrixXd c = lopsided(361);
  std::mt19937_64 rng(17);
  for (int seed = 0; seed < 10; ++seed) {
    const synth::Similarity T = randomSimilarity(rng);
    Eigen::MatrixXd moved(c.rows(), 2), mirrored = c;
    for (Eigen::Index s = 0; s < c.rows(); ++s) moved.row(s) = T(c.row(s).transpose()).transpose();
    mirrored.col(0) *= -1.0;
    CHECK(synth::chamferDistance(c, moved) < 1e-6);
    CHECK(synth::chamferDistance(moved, c) < 1e-6);
    // the mirror image is another shape: as far from c whichever is turned
    const double m = synth::chamferDistance(c, mirrored);
    CHECK(m > 0.05);
    CHECK(synth::chamferDistance(mirrored, c) == doctest::Approx(m).epsilon(1e-6));
  }
  // a circle against an ellipse of the same RMS radius: every point moves, but not far
  Eigen::MatrixXd circle(360, 2), ellipse(360, 2);
  for (int s = 0; s < 360; ++s) {
    const double a = 2.0 * std::numbers::pi * s / 360.0;
    circle.row(s) << std::cos(a), std::sin(a);
    ellipse.row(s) << 1.2 * std::cos(a), 0.8 * std::sin(a);
  }
  const double e = synth::chamferDistance(circle, ellipse);
  // each way the mean distance lies between 0 and the largest gap between the curves (0.2 after scaling)
  CHECK(e > 0.05);
  CHECK(e < 2 * 0.25);
}
