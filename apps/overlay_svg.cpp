#include "apps/overlay_svg.hpp"

#include <algorithm>

#include "apps/svg.hpp"

namespace mechsynth::apps {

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
  std::vector<std::string> labels{target.label};
  for (const auto& c : curves) labels.push_back(c.label);
  SvgCanvas svg(x0, x1, y0, y1, 560, 420, true, SvgCanvas::legendWidth(labels));
  std::vector<std::pair<std::string, Style>> legend;
  const Style tStyle{"#999", dense ? 7.0 : 1.0, dense ? "none" : "#999", 0.6, ""};
  auto column = [](const Eigen::MatrixXd& p, int c) {
    std::vector<double> v(static_cast<size_t>(p.rows()));
    for (Eigen::Index k = 0; k < p.rows(); ++k) v[static_cast<size_t>(k)] = p(k, c);
    return v;
  };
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

}  // namespace mechsynth::apps
