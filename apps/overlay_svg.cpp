#include "apps/overlay_svg.hpp"

#include <algorithm>

#include "apps/svg.hpp"

namespace mechsynth::apps {

namespace {

std::vector<double> column(const Eigen::MatrixXd& p, int c) {
  std::vector<double> v(static_cast<size_t>(p.rows()));
  for (Eigen::Index k = 0; k < p.rows(); ++k) v[static_cast<size_t>(k)] = p(k, c);
  return v;
}

// The legend's labels: the target's, then each curve's.
std::vector<std::string> labelsOf(const Curve& target, const std::vector<Curve>& curves) {
  std::vector<std::string> labels{target.label};
  for (const auto& c : curves) labels.push_back(c.label);
  return labels;
}

Style targetStyle(bool dense) { return {"#999", dense ? 7.0 : 1.0, dense ? "none" : "#999", 0.6, ""}; }

// Coordinate c (0: x, 1: y) of the target and the curves against time.
std::string againstTime(int c, const Curve& target, bool dense, const std::vector<Curve>& curves, const std::string& unit,
                        int legend_width) {
  std::vector<double> ts = target.t, vs = column(target.points, c);
  for (const auto& k : curves) {
    ts.insert(ts.end(), k.t.begin(), k.t.end());
    const auto v = column(k.points, c);
    vs.insert(vs.end(), v.begin(), v.end());
  }
  const auto [t0, t1] = paddedRange(ts, 0.02);
  const auto [v0, v1] = paddedRange(vs, 0.1);
  SvgCanvas svg(t0, t1, v0, v1, 560, 220, false, legend_width);
  const Style ts_style = targetStyle(dense);
  if (dense) svg.polyline(target.t, column(target.points, c), ts_style);
  else
    for (Eigen::Index k = 0; k < target.points.rows(); ++k) svg.circle(target.t[static_cast<size_t>(k)], target.points(k, c), 5, ts_style);
  for (size_t i = 0; i < curves.size(); ++i)
    svg.polyline(curves[i].t, column(curves[i].points, c), seriesStyle(curves[i].series >= 0 ? static_cast<size_t>(curves[i].series) : i, 1.6));
  const std::string axis = c == 0 ? "x" : "y";
  svg.title(axis + " against time");
  svg.axisLabels("t [s]", axis + " [" + unit + "]");
  return svg.str();
}

}  // namespace

std::string trajectoryOverlay(const std::string& title, const Curve& target, bool dense, const std::vector<Curve>& curves,
                              const std::string& unit) {
  std::vector<double> xs, ys;
  auto collect = [&](const Eigen::MatrixXd& p) {
    for (Eigen::Index k = 0; k < p.rows(); ++k) xs.push_back(p(k, 0)), ys.push_back(p(k, 1));
  };
  collect(target.points);
  for (const auto& c : curves) collect(c.points);
  auto [x0, x1] = paddedRange(xs, 0.15);
  auto [y0, y1] = paddedRange(ys, 0.15);
  SvgCanvas svg(x0, x1, y0, y1, 560, 420, true, SvgCanvas::legendWidth(labelsOf(target, curves)));
  std::vector<std::pair<std::string, Style>> legend;
  const Style tStyle = targetStyle(dense);
  if (dense) svg.polyline(column(target.points, 0), column(target.points, 1), tStyle);
  else
    for (Eigen::Index k = 0; k < target.points.rows(); ++k) svg.circle(target.points(k, 0), target.points(k, 1), 5, tStyle);
  legend.emplace_back(target.label, tStyle);
  for (size_t i = 0; i < curves.size(); ++i) {
    const Style s = seriesStyle(curves[i].series >= 0 ? static_cast<size_t>(curves[i].series) : i, 1.6);
    svg.polyline(column(curves[i].points, 0), column(curves[i].points, 1), s);
    legend.emplace_back(curves[i].label, s);
  }
  svg.legend(legend);
  svg.title(title);
  svg.axisLabels("x [" + unit + "]", "y [" + unit + "]");
  return svg.str();
}

std::string timedOverlay(const std::string& title, const Curve& target, bool dense, const std::vector<Curve>& curves,
                         const std::string& unit) {
  const int legend = SvgCanvas::legendWidth(labelsOf(target, curves));
  return stackedSvg({trajectoryOverlay(title, target, dense, curves, unit), againstTime(0, target, dense, curves, unit, legend),
                     againstTime(1, target, dense, curves, unit, legend)});
}

}  // namespace mechsynth::apps
