// What the timing-free network reads (path_descriptor.hpp): the same curve
// through other points, traced at another speed, started elsewhere and moved
// by a random similarity gives the same descriptor (one of its two frames
// within a bound set by how well the points resolve the curve); with only a
// shift allowed a turned curve reads differently; bad paths are refused.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "mechsynth/synth/synthesis/path_descriptor.hpp"

using namespace mechsynth;

namespace {

constexpr double kPi = std::numbers::pi;

// A random closed curve: a few random harmonics around a dominant first one.
struct RandomCurve {
  std::vector<std::complex<double>> c;  // c[k] for k = -3 .. 3
  explicit RandomCurve(std::mt19937_64& rng) {
    std::normal_distribution<double> g(0.0, 1.0);
    for (int k = -3; k <= 3; ++k) {
      const double w = k == 1 ? 10.0 : k == 0 ? 0.0 : 2.0 / std::abs(k);
      c.emplace_back(w * g(rng) + (k == 1 ? 10.0 : 0.0), w * g(rng));
    }
  }
  std::complex<double> at(double s) const {  // s in [0, 1)
    std::complex<double> z = 0;
    for (int k = -3; k <= 3; ++k) z += c[static_cast<size_t>(k + 3)] * std::polar(1.0, 2.0 * kPi * k * s);
    return z;
  }
};

// n points of the curve from parameter s0, traced at the uneven speed s(u) = u + a sin(2 pi u) / (2 pi).
void points(const RandomCurve& curve, int n, double s0, double a, const synth::Similarity& T, std::vector<double>& x,
            std::vector<double>& y) {
  x.clear(), y.clear();
  for (int i = 0; i < n; ++i) {
    const double u = static_cast<double>(i) / n;
    const std::complex<double> z = curve.at(s0 + u + a * std::sin(2.0 * kPi * u) / (2.0 * kPi));
    const Eigen::Vector2d p = T(Eigen::Vector2d(z.real(), z.imag()));
    x.push_back(p.x()), y.push_back(p.y());
  }
}

double maxDifference(const synth::PathDescriptor& a, const synth::PathDescriptor& b) {
  double d = 0;
  for (size_t k = 0; k < a.points.size(); ++k) d = std::max(d, static_cast<double>(std::abs(a.points[k] - b.points[k])));
  return d;
}

}  // namespace

TEST_CASE("path descriptor: invariant to the points' start, speed and a similarity, 30 random curves") {
  const synth::PlacementFreedom all{true, true, true};
  std::mt19937_64 rng(4242);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  double worstScale = 0;
  std::vector<double> diff;
  for (int c = 0; c < 30; ++c) {
    const RandomCurve curve(rng);
    std::vector<double> x, y, x2, y2;
    points(curve, 400, 0.0, 0.0, {}, x, y);
    const synth::Similarity T{0.2 + 3.0 * u(rng), 2.0 * kPi * u(rng), Eigen::Vector2d(50.0 * u(rng), -50.0 * u(rng))};
    points(curve, 400, u(rng), 0.6 * u(rng), T, x2, y2);
    const auto a = synth::describePath(x, y, all), b = synth::describePath(x2, y2, all);
    REQUIRE(a.size() == 2);
    REQUIRE(b.size() == 2);
    REQUIRE(a[0].points.size() == 128);
    // the same frame up to the half-turn ambiguity: one of b's is a[0]
    const double d = std::min(maxDifference(a[0], b[0]), maxDifference(a[0], b[1]));
    diff.push_back(d);
    worstScale = std::max(worstScale, std::abs(b[0].size / a[0].size / T.scale - 1.0));
  }
  std::sort(diff.begin(), diff.end());
  MESSAGE("descriptor difference (unit RMS size): median " << diff[15] << ", worst " << diff.back()
                                                           << "; size ratio off by " << worstScale);
  // 400 points resolve the curve to about 1e-4 of its size; the frame's turn
  // and start are as well held as c_-1 is large, which these curves vary
  CHECK(diff[15] < 1e-3);
  CHECK(diff.back() < 1e-2);
  CHECK(worstScale < 1e-3);  // the size follows the similarity's scale
}

TEST_CASE("path descriptor: a shift alone is removed, a turn is not, and one frame is read") {
  std::mt19937_64 rng(77);
  const RandomCurve curve(rng);
  std::vector<double> x, y, x2, y2, x3, y3;
  points(curve, 300, 0.0, 0.0, {}, x, y);
  points(curve, 300, 0.37, 0.3, {1.0, 0.0, Eigen::Vector2d(12.0, -7.0)}, x2, y2);
  points(curve, 300, 0.37, 0.3, {1.0, 0.8, Eigen::Vector2d(12.0, -7.0)}, x3, y3);
  const synth::PlacementFreedom shift{true, false, false};
  const auto a = synth::describePath(x, y, shift), b = synth::describePath(x2, y2, shift),
             c = synth::describePath(x3, y3, shift);
  REQUIRE(a.size() == 1);
  CHECK(maxDifference(a[0], b[0]) < 2e-3 * a[0].size);
  CHECK(maxDifference(a[0], c[0]) > 0.1 * a[0].size);
}

TEST_CASE("path descriptor: fewer than 3 points, points that span no curve, a NaN are refused") {
  const synth::PlacementFreedom all{true, true, true};
  const std::vector<double> two{0.0, 1.0}, three{1.0, 1.0, 1.0}, line{0.0, 1.0, 2.0}, zero(3, 0.0);
  CHECK_THROWS_WITH_AS(synth::describePath(two, two, all), "a path needs at least 3 points", std::invalid_argument);
  CHECK_THROWS_WITH_AS(synth::describePath(three, three, all), "the path's points do not span a curve",
                       std::invalid_argument);
  const std::vector<double> nan{0.0, std::nan(""), 1.0};
  CHECK_THROWS_WITH_AS(synth::describePath(line, nan, all), "a path's point is not finite", std::invalid_argument);
  // points on a line span a (degenerate) curve: read, not refused
  CHECK(synth::describePath(line, zero, all).size() == 2);
}
