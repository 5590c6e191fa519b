#include "mechsynth/synth/synthesis/path_descriptor.hpp"

#include <cmath>
#include <complex>
#include <numbers>
#include <stdexcept>

namespace mechsynth::synth {

namespace {

using Complex = std::complex<double>;

// The closed polygon through the points, read at arc length s (any real, taken modulo its length).
class ClosedPolygon {
 public:
  ClosedPolygon(std::span<const double> x, std::span<const double> y) {
    for (size_t i = 0; i < x.size(); ++i) p_.emplace_back(x[i], y[i]);
    s_.push_back(0.0);
    for (size_t i = 0; i < p_.size(); ++i) s_.push_back(s_.back() + std::abs(p_[(i + 1) % p_.size()] - p_[i]));
  }
  double length() const { return s_.back(); }
  Complex at(double s) const {
    s = std::fmod(s, length());
    if (s < 0) s += length();
    // the segment holding s: s_[i] <= s < s_[i + 1]
    size_t lo = 0, hi = p_.size();
    while (hi - lo > 1) {
      const size_t mid = (lo + hi) / 2;
      (s_[mid] <= s ? lo : hi) = mid;
    }
    const double d = s_[lo + 1] - s_[lo];
    const double u = d > 0 ? (s - s_[lo]) / d : 0.0;
    return p_[lo] + u * (p_[(lo + 1) % p_.size()] - p_[lo]);
  }
  /// samples points from arc length `start`, equally spaced.
  std::vector<Complex> resample(double start, int samples) const {
    std::vector<Complex> z(static_cast<size_t>(samples));
    for (int j = 0; j < samples; ++j) z[static_cast<size_t>(j)] = at(start + length() * j / samples);
    return z;
  }

 private:
  std::vector<Complex> p_;
  std::vector<double> s_;  // cumulative length at each vertex, the closing segment's end last
};

Complex harmonic(const std::vector<Complex>& z, int k) {
  Complex c = 0;
  const double n = static_cast<double>(z.size());
  for (size_t j = 0; j < z.size(); ++j) c += z[j] * std::polar(1.0, -2.0 * std::numbers::pi * k * static_cast<double>(j) / n);
  return c / n;
}

}  // namespace

std::vector<float> PathDescriptor::inFrame(std::span<const double> x, std::span<const double> y) const {
  const Complex centre(centre_x, centre_y), turn = std::polar(1.0, angle);
  const double scale = freedom.scale ? 1.0 / size : 1.0;
  std::vector<float> out;
  for (size_t i = 0; i < x.size(); ++i) {
    const Complex v(x[i], y[i]);
    const Complex w = (freedom.shift ? turn * (v - centre) : v) * scale;
    out.push_back(static_cast<float>(w.real())), out.push_back(static_cast<float>(w.imag()));
  }
  return out;
}

std::vector<PathDescriptor> describePath(std::span<const double> x, std::span<const double> y,
                                         const PlacementFreedom& freedom, int samples) {
  if (x.size() != y.size() || x.size() < 3) throw std::invalid_argument("a path needs at least 3 points");
  for (size_t i = 0; i < x.size(); ++i)
    if (!std::isfinite(x[i]) || !std::isfinite(y[i])) throw std::invalid_argument("a path's point is not finite");
  const ClosedPolygon poly(x, y);
  const double L = poly.length();
  const std::vector<Complex> z = poly.resample(0.0, samples);
  Complex mean = 0;
  for (const Complex& v : z) mean += v / static_cast<double>(samples);
  double size = 0;
  for (const Complex& v : z) size += std::norm(v - mean) / samples;
  size = std::sqrt(size);
  if (!(L > 0) || !(size > 1e-12 * L)) throw std::invalid_argument("the path's points do not span a curve");
  const Complex c1 = harmonic(z, 1), cm = harmonic(z, -1);
  // Moving the start by u of the length multiplies c_k by exp(2 pi i k u),
  // turning by a multiplies every c_k by exp(i a).
  struct Frame {
    double u, a;
  };
  std::vector<Frame> frames;
  const double pi = std::numbers::pi;
  if (freedom.rotate) {
    const double a = -(std::arg(c1) + std::arg(cm)) / 2, u = (std::arg(cm) - std::arg(c1)) / (4 * pi);
    frames = {{u, a}, {u + 0.5, a + pi}};
  } else {
    // the dominant of the two harmonics (a curve traced clockwise has c_-1's)
    frames = {std::abs(c1) >= std::abs(cm) ? Frame{-std::arg(c1) / (2 * pi), 0.0} : Frame{std::arg(cm) / (2 * pi), 0.0}};
  }
  std::vector<PathDescriptor> out;
  for (const Frame& fr : frames) {
    const std::vector<Complex> r = poly.resample(fr.u * L, samples);
    Complex centre = 0;
    for (const Complex& v : r) centre += v / static_cast<double>(samples);
    PathDescriptor d;
    for (const Complex& v : r) d.size += std::norm(v - centre) / samples;
    d.size = std::sqrt(d.size);
    const Complex turn = std::polar(1.0, fr.a);
    const double scale = freedom.scale ? 1.0 / d.size : 1.0;
    d.centre_x = centre.real(), d.centre_y = centre.imag(), d.angle = fr.a, d.freedom = freedom;
    for (const Complex& v : r) {
      const Complex w = (freedom.shift ? turn * (v - centre) : v) * scale;
      d.points.push_back(static_cast<float>(w.real())), d.points.push_back(static_cast<float>(w.imag()));
    }
    out.push_back(std::move(d));
  }
  return out;
}

}  // namespace mechsynth::synth
