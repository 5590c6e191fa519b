#include "mechsynth/synth/synthesis/path_alignment.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace mechsynth::synth {

Eigen::Vector2d Similarity::operator()(const Eigen::Vector2d& x) const {
  const double c = std::cos(angle), s = std::sin(angle);
  return scale * Eigen::Vector2d(c * x.x() - s * x.y(), s * x.x() + c * x.y()) + shift;
}

namespace {

// Every row of pts moved by t: one cosine and sine for all (a screen places
// hundreds of thousands of samples), in Similarity's own expression.
Eigen::MatrixXd moved(const Similarity& t, const Eigen::MatrixXd& pts) {
  const double c = std::cos(t.angle), s = std::sin(t.angle);
  Eigen::MatrixXd m(pts.rows(), 2);
  for (Eigen::Index i = 0; i < pts.rows(); ++i) {
    const double x = pts(i, 0), y = pts(i, 1);
    m.row(i) = (t.scale * Eigen::Vector2d(c * x - s * y, s * x + c * y) + t.shift).transpose();
  }
  return m;
}

// The ordered match with the first point at sample `anchor`: dynamic
// programming over the samples from there around the cycle (prefix
// minima); d2 holds each point's squared distance to each sample (K x S,
// a point's row after row), shared by the anchors.
PathMatch matchFrom(const std::vector<double>& d2, size_t K, Eigen::Index S, Eigen::Index anchor) {
  const auto n = static_cast<size_t>(S), a = static_cast<size_t>(anchor);
  // kept between calls: a screen matches thousands of curves
  thread_local std::vector<double> best;
  thread_local std::vector<int32_t> from;
  best.resize(n);
  from.resize(K * n);  // row 0 is never read
  // sample (anchor + j) mod S at j: row i's two runs, from the anchor to the end and from 0
  const double* d = d2.data();
  best[0] = d[a];
  std::fill(best.begin() + 1, best.end(), 1e300);
  for (size_t i = 1; i < K; ++i) {
    const double* row = d2.data() + i * n;
    double low = 1e300;
    int32_t arg = 0;
    int32_t* f = from.data() + i * n;
    auto run = [&](size_t j0, size_t j1, const double* r) {
      for (size_t j = j0; j < j1; ++j) {
        if (best[j] < low) low = best[j], arg = static_cast<int32_t>(j);
        best[j] = low + r[j - j0];
        f[j] = arg;
      }
    };
    run(0, n - a, row + a);
    run(n - a, n, row);
  }
  PathMatch m;
  m.sample.resize(K);
  m.wrapped.resize(K);
  auto j = static_cast<size_t>(std::min_element(best.begin(), best.end()) - best.begin());
  m.cost = best[j];
  for (size_t i = K; i-- > 0;) {
    const auto at = static_cast<Eigen::Index>((a + j) % n);
    m.sample[i] = at;
    m.wrapped[i] = at < anchor;
    if (i > 0) j = static_cast<size_t>(from[i * n + j]);
  }
  return m;
}

}  // namespace

PathMatch orderedMatch(const Eigen::MatrixXd& curve, std::span<const double> x, std::span<const double> y) {
  const Eigen::Index S = curve.rows();
  const size_t K = x.size(), n = static_cast<size_t>(S);
  thread_local std::vector<double> d2;
  d2.resize(K * n);
  for (size_t i = 0; i < K; ++i)
    for (Eigen::Index s = 0; s < S; ++s) {
      const double dx = curve(s, 0) - x[i], dy = curve(s, 1) - y[i];
      d2[i * n + static_cast<size_t>(s)] = dx * dx + dy * dy;
    }
  // The first point's sample: each of the three nearest local minima of its
  // distance along the cycle (the nearest alone can belong to another
  // passage of a crossing curve).
  std::vector<std::pair<double, Eigen::Index>> minima;
  for (size_t s = 0; s < n; ++s) {
    const double here = d2[s], before = d2[s == 0 ? n - 1 : s - 1], after = d2[s + 1 == n ? 0 : s + 1];
    if (here <= before && here <= after) minima.emplace_back(here, static_cast<Eigen::Index>(s));
  }
  if (minima.empty()) minima.emplace_back(d2[0], 0);
  std::sort(minima.begin(), minima.end());
  PathMatch best;
  best.cost = -1.0;
  for (size_t a = 0; a < std::min<size_t>(3, minima.size()); ++a) {
    PathMatch m = matchFrom(d2, K, S, minima[a].second);
    if (best.cost < 0.0 || m.cost < best.cost) best = std::move(m);
  }
  return best;
}

Similarity fitSimilarity(const Eigen::MatrixXd& src, const Eigen::MatrixXd& dst, PlacementFreedom freedom) {
  Similarity t;
  if (!freedom.shift || src.rows() == 0) return t;
  const Eigen::Vector2d ms = src.colwise().mean().transpose(), md = dst.colwise().mean().transpose();
  double dot = 0.0, cross = 0.0, var = 0.0;
  for (Eigen::Index i = 0; i < src.rows(); ++i) {
    const Eigen::Vector2d a = src.row(i).transpose() - ms, b = dst.row(i).transpose() - md;
    dot += a.dot(b), cross += a.x() * b.y() - a.y() * b.x(), var += a.squaredNorm();
  }
  if (freedom.rotate) t.angle = std::atan2(cross, dot);
  // the scale of least squares for that rotation; none from points that coincide
  if (freedom.scale && var > 0.0) {
    const double along = freedom.rotate ? std::hypot(dot, cross) : dot;
    if (along > 0.0) t.scale = along / var;
    t.scale = std::clamp(t.scale, freedom.min_scale, std::max(freedom.min_scale, freedom.max_scale));
  }
  t.shift = md - Similarity{t.scale, t.angle, Eigen::Vector2d::Zero()}(ms);
  return t;
}

PathAlignment alignPath(const Eigen::MatrixXd& curve, std::span<const double> x, std::span<const double> y,
                        PlacementFreedom freedom) {
  const size_t K = x.size();
  const Eigen::Index S = curve.rows();
  auto placed = [&](const Similarity& t) { return moved(t, curve); };
  if (!freedom.any() || S < 2 || K < 2) return {Similarity{}, orderedMatch(curve, x, y)};
  Eigen::MatrixXd dst(static_cast<Eigen::Index>(K), 2), src(static_cast<Eigen::Index>(K), 2);
  for (size_t i = 0; i < K; ++i) dst(static_cast<Eigen::Index>(i), 0) = x[i], dst(static_cast<Eigen::Index>(i), 1) = y[i];
  // arc length along the curve and the points' shares of the target's polyline
  std::vector<double> arc(static_cast<size_t>(S), 0.0);
  for (Eigen::Index s = 1; s < S; ++s)
    arc[static_cast<size_t>(s)] = arc[static_cast<size_t>(s - 1)] + (curve.row(s) - curve.row(s - 1)).norm();
  const double length = arc.back();
  std::vector<double> share(K, 0.0);
  for (size_t i = 1; i < K; ++i) share[i] = share[i - 1] + (dst.row(static_cast<Eigen::Index>(i)) - dst.row(static_cast<Eigen::Index>(i - 1))).norm();
  const double closed = share.back() + (dst.row(0) - dst.row(static_cast<Eigen::Index>(K) - 1)).norm();
  if (length <= 0.0 || closed <= 0.0) return {Similarity{}, orderedMatch(curve, x, y)};
  auto sampleAt = [&](double a) {
    a = std::fmod(a, length);
    return static_cast<Eigen::Index>(std::lower_bound(arc.begin(), arc.end(), a) - arc.begin()) % S;
  };
  auto costOf = [&](const Similarity& t) {
    const Eigen::MatrixXd at = moved(t, src);
    double c = 0.0;
    for (Eigen::Index i = 0; i < at.rows(); ++i) c += (at.row(i) - dst.row(i)).squaredNorm();
    return c;
  };
  // start guesses: the points spread over all, or part, of the curve from 24 starting places
  std::vector<std::pair<double, Similarity>> guesses;
  for (const double extent : {1.0, 0.7, 0.5, 0.35, 0.25}) {
    for (int o = 0; o < 24; ++o) {
      for (size_t i = 0; i < K; ++i)
        src.row(static_cast<Eigen::Index>(i)) = curve.row(sampleAt(length * (o / 24.0 + extent * share[i] / closed)));
      const Similarity t = fitSimilarity(src, dst, freedom);
      guesses.emplace_back(costOf(t), t);
    }
  }
  std::sort(guesses.begin(), guesses.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  PathAlignment best;
  best.match.cost = -1.0;
  for (size_t g = 0; g < std::min<size_t>(8, guesses.size()); ++g) {
    Similarity t = guesses[g].second;
    Eigen::MatrixXd now = placed(t);
    PathMatch m = orderedMatch(now, x, y);
    for (int it = 0; it < 50; ++it) {
      // each point's nearest place on the placed curve's segments beside its
      // sample (between samples, so that the fit does not stall at their spacing)
      for (size_t i = 0; i < K; ++i) {
        const Eigen::Index s = m.sample[i];
        const Eigen::Vector2d q = dst.row(static_cast<Eigen::Index>(i)).transpose();
        Eigen::Vector2d at = curve.row(s).transpose();
        double nearest = (now.row(s).transpose() - q).squaredNorm();
        for (const Eigen::Index o : {(s + S - 1) % S, (s + 1) % S}) {
          const Eigen::Vector2d a = now.row(s).transpose(), e = now.row(o).transpose() - a;
          const double u = e.squaredNorm() > 0.0 ? std::clamp((q - a).dot(e) / e.squaredNorm(), 0.0, 1.0) : 0.0;
          if (const double d = (a + u * e - q).squaredNorm(); d < nearest)
            nearest = d, at = ((1.0 - u) * curve.row(s) + u * curve.row(o)).transpose();
        }
        src.row(static_cast<Eigen::Index>(i)) = at.transpose();
      }
      const Similarity next = fitSimilarity(src, dst, freedom);
      Eigen::MatrixXd moved = placed(next);
      PathMatch mn = orderedMatch(moved, x, y);
      if (costOf(next) >= m.cost * (1.0 - 1e-6) && mn.cost >= m.cost * (1.0 - 1e-6)) break;
      t = next, m = std::move(mn), now = std::move(moved);
      m.cost = std::min(m.cost, costOf(t));
    }
    if (best.match.cost < 0.0 || m.cost < best.match.cost) best = {t, std::move(m)};
  }
  return best;
}

namespace {

// Centred on the mean, at unit RMS radius (nothing to scale for a point).
Eigen::MatrixXd normalisedShape(const Eigen::MatrixXd& c) {
  Eigen::MatrixXd z = c.rowwise() - c.colwise().mean();
  const double r = std::sqrt(z.rowwise().squaredNorm().mean());
  if (r > 0.0) z /= r;
  return z;
}

// One way: the mean over a's rows of the distance to the nearest of b's.
double meanNearest(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  double sum = 0.0;
  for (Eigen::Index i = 0; i < a.rows(); ++i) sum += std::sqrt((b.rowwise() - a.row(i)).rowwise().squaredNorm().minCoeff());
  return sum / static_cast<double>(a.rows());
}

}  // namespace

double chamferDistance(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  if (a.rows() == 0 || b.rows() == 0) return std::nan("");
  const Eigen::MatrixXd za = normalisedShape(a), zb = normalisedShape(b);
  auto at = [&](double angle) {
    const double c = std::cos(angle), s = std::sin(angle);
    Eigen::Matrix2d R;
    R << c, s, -s, c;  // rows times R^T: each row turned by angle
    const Eigen::MatrixXd turned = zb * R;
    return meanNearest(za, turned) + meanNearest(turned, za);
  };
  // every 5 degrees, then a golden-section search around the best
  const double pi = std::acos(-1.0), step = pi / 36.0;
  double best = at(0.0), where = 0.0;
  for (int k = 1; k < 72; ++k)
    if (const double v = at(k * step); v < best) best = v, where = k * step;
  double lo = where - step, hi = where + step;
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo), f1 = at(x1), f2 = at(x2);
  for (int it = 0; it < 40; ++it) {
    if (f1 < f2) hi = x2, x2 = x1, f2 = f1, x1 = hi - g * (hi - lo), f1 = at(x1);
    else lo = x1, x1 = x2, f1 = f2, x2 = lo + g * (hi - lo), f2 = at(x2);
  }
  return std::min({best, f1, f2});
}

}  // namespace mechsynth::synth
