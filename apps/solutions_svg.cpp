#include "apps/solutions_svg.hpp"

#include "apps/simulation_report.hpp"
#include "apps/svg.hpp"
#include "mechsynth/multibody/integrator/simulator.hpp"
#include "mechsynth/multibody/model/geometry.hpp"

namespace mechsynth::apps {

std::vector<DrawnMechanism> designsWithCognates(const multibody::Model& model, const std::vector<std::vector<double>>& designs,
                                                const std::vector<std::string>& labels,
                                                std::vector<std::vector<synth::Cognate>>& kept) {
  kept.assign(designs.size(), {});
  std::vector<DrawnMechanism> drawn;
  for (size_t k = 0; k < designs.size(); ++k) {
    drawn.push_back({labels[k], &model, designs[k], static_cast<int>(k), false});
    try {
      kept[k] = synth::fourBarCognates(model, designs[k]);
    } catch (const std::invalid_argument&) {
      continue;  // not a four-bar with its output on the coupler: no cognates
    }
    for (const auto& g : kept[k]) drawn.push_back({"its " + g.name + " cognate", &g.model, designs[k], static_cast<int>(k), true});
  }
  return drawn;
}

std::string solutionsSvg(const std::string& title, const Eigen::MatrixXd& target, const std::vector<DrawnMechanism>& drawn) {
  struct Run {
    multibody::SimulationResult r;
    multibody::Geometry g;
  };
  std::vector<Run> runs;
  std::vector<double> xs, ys;
  for (Eigen::Index k = 0; k < target.rows(); ++k) xs.push_back(target(k, 0)), ys.push_back(target(k, 1));
  for (const DrawnMechanism& d : drawn) {
    multibody::Simulator sim(*d.model, {});
    Run run{sim.run(d.parameters), multibody::computeGeometry(*d.model, d.parameters, {})};
    for (Eigen::Index k = 0; k < run.r.points.rows(); ++k) xs.push_back(run.r.points(k, 0)), ys.push_back(run.r.points(k, 1));
    for (const auto& j : d.model->joints())  // the pivots too: a cognate's may lie far from the curve
      if (j.i == multibody::kGround || j.j == multibody::kGround) {
        const auto& s = run.g.value.s[static_cast<size_t>(d.model->attachment(multibody::kGround, j.at))];
        xs.push_back(s.x()), ys.push_back(s.y());
      }
    runs.push_back(std::move(run));
  }
  auto [x0, x1] = paddedRange(xs, 0.1);
  auto [y0, y1] = paddedRange(ys, 0.1);
  y1 += (y1 - y0) * 0.05 * static_cast<double>(drawn.size() + 1);  // room for the legend
  SvgCanvas svg(x0, x1, y0, y1, 720, 540, true);
  static const char* colours[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b"};
  std::vector<std::pair<std::string, Style>> legend;
  for (size_t i = 0; i < drawn.size(); ++i) {
    const std::string colour = colours[drawn[i].colour % 6];
    const std::string dash = drawn[i].dashed ? "6 3" : "";
    const auto& pts = runs[i].r.points;
    std::vector<double> cx, cy;
    for (Eigen::Index k = 0; k < pts.rows(); ++k) cx.push_back(pts(k, 0)), cy.push_back(pts(k, 1));
    const Style s{colour, 1.6, "none", 1.0, dash};
    svg.polyline(cx, cy, s);
    if (pts.rows() > 0) drawPose(svg, *drawn[i].model, runs[i].g, runs[i].r, 0, colour, "none", dash);
    legend.emplace_back(drawn[i].label, s);
  }
  const Style dots{"#222", 1.0, "#222", 0.8, ""};
  for (Eigen::Index k = 0; k < target.rows(); ++k) svg.circle(target(k, 0), target(k, 1), 3.5, dots);
  legend.emplace_back("target points", dots);
  svg.legend(legend);
  svg.title(title);
  const std::string unit = drawn.empty() ? "mm" : drawn.front().model->lengthUnit();
  svg.axisLabels("x [" + unit + "]", "y [" + unit + "]");
  return svg.str();
}

}  // namespace mechsynth::apps
