// compare's pictures and pages: the RMSE distribution, the drawn cases
// (true and estimated trajectories; with --view each moving, every method
// beside the truth) and one case's several exact solutions.
#include "apps/compare_pictures.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "apps/overlay_svg.hpp"
#include "apps/solutions_svg.hpp"
#include "apps/svg.hpp"
#include "apps/view_scene.hpp"
#include "apps/view_solutions.hpp"
#include "mechsynth/common/atomic_file.hpp"
#include "mechsynth/multibody/integrator/simulator.hpp"
#include "mechsynth/synth/synthesis/cognates.hpp"

namespace mechsynth::apps {

std::string formatted(double v, int digits) {
  std::ostringstream os;
  os.precision(digits);
  os << v;
  return os.str();
}

namespace {

// A case's target as a page draws it: a trajectory at the model's output instants, or a path's points.
nlohmann::json caseTarget(const multibody::Model& model, const synth::CaseResult& c, bool path) {
  std::vector<double> x, y;
  for (Eigen::Index k = 0; k < c.target.rows(); ++k) x.push_back(c.target(k, 0)), y.push_back(c.target(k, 1));
  return targetJson(path ? std::vector<double>{} : multibody::Simulator(model, {}).outputTimes(), x, y);
}

// One case animated: the true mechanism and each method's answer side by side on one clock (case_N.html).
void writeCasePage(const CompareJob& job, const multibody::Model& model, const synth::ComparisonOptions& opt,
                   const std::vector<synth::ComparedMethod>& methods, size_t shown, const synth::CaseResult& c, int i) {
  std::vector<DrawnMechanism> drawn{{"true mechanism", &model, c.truth, 0, false}};
  for (size_t m = 0; m < shown; ++m)
    drawn.push_back({methods[m].label + " (" + formatted(c.result[m].score) + " " + model.lengthUnit() + ")", &model,
                     c.result[m].parameters, static_cast<int>(m + 1), false});
  const std::string name = "case_" + std::to_string(i) + ".html";
  common::writeFileAtomically((std::filesystem::path(job.out) / name).string(),
                              mechanismsPage("case " + std::to_string(i) + ": the true mechanism and each method's",
                                             drawn, caseTarget(model, c, opt.free_points > 0)));
}

}  // namespace

// sorted log10 RMSE per method against the case's rank: the whole distribution at a glance
std::string distribution(const std::vector<synth::CaseResult>& cases, const std::vector<std::string>& labels,
                         const std::string& unit) {
  std::vector<std::vector<double>> ys(labels.size());
  std::vector<double> all;
  for (size_t m = 0; m < labels.size(); ++m) {
    for (const auto& c : cases) ys[m].push_back(std::log10(std::max(c.result[m].score, 1e-12)));
    std::sort(ys[m].begin(), ys[m].end());
    all.insert(all.end(), ys[m].begin(), ys[m].end());
  }
  const auto [y0, y1] = paddedRange(all);
  // the legend beside the curves, one colour and dash per method (the case pictures' own)
  SvgCanvas svg(0, 100, y0, y1, 720, 460, false, SvgCanvas::legendWidth(labels));
  std::vector<std::pair<std::string, Style>> legend;
  for (size_t m = 0; m < labels.size(); ++m) {
    std::vector<double> x;
    for (size_t k = 0; k < ys[m].size(); ++k) x.push_back(100.0 * (static_cast<double>(k) + 0.5) / static_cast<double>(ys[m].size()));
    const Style s = seriesStyle(m);
    svg.polyline(x, ys[m], s);
    legend.emplace_back(labels[m], s);
  }
  svg.legend(legend);
  svg.title("trajectory RMSE per method, cases sorted");
  svg.axisLabels("share of cases [%]", "log10 RMSE [" + unit + "]");
  return svg.str();
}

// The first case where a method's search found two or more distinct exact
// mechanisms: each drawn moving through the points, its cognates dashed
// (solutions_case_N.svg, with `view` also solutions_case_N.html, moving side
// by side). The files' name without its extension; empty when none did.
std::string drawSolutions(const multibody::Model& model, const std::vector<synth::ComparedMethod>& methods,
                          const std::vector<synth::CaseResult>& cases, const std::string& out, bool view) {
  for (size_t i = 0; i < cases.size(); ++i)
    for (size_t m = 0; m < cases[i].exact_found.size(); ++m) {
      if (cases[i].exact_found[m] < 2) continue;
      const synth::CaseResult& c = cases[i];
      const auto designs = synth::exactDesigns(model, c, m);
      std::vector<std::string> labels;
      for (size_t k = 0; k < designs.size(); ++k) labels.push_back("solution " + std::to_string(k + 1));
      std::vector<std::vector<synth::Cognate>> cognates;
      const std::vector<DrawnMechanism> drawn = designsWithCognates(model, designs, labels, cognates);
      const std::string name = "solutions_case_" + std::to_string(i);
      const std::string title = "case " + std::to_string(i) + ", " + methods[m].label + ": " +
                                std::to_string(designs.size()) + " exact mechanisms";
      common::writeFileAtomically((std::filesystem::path(out) / (name + ".svg")).string(), solutionsSvg(title, c.target, drawn));
      if (view)
        common::writeFileAtomically((std::filesystem::path(out) / (name + ".html")).string(),
                                    mechanismsPage(title, drawn, caseTarget(model, c, true)));
      return name;
    }
  return {};
}

// The true trajectory and each method's, for the first cases (the paper's figures 9 and 10); their file names.
std::vector<std::string> writeOverlays(const CompareJob& job, const multibody::Model& model,
                                       const synth::ComparisonOptions& opt,
                                       const std::vector<synth::ComparedMethod>& methods, size_t shown,
                                       const std::vector<synth::CaseResult>& cases) {
  namespace fs = std::filesystem;
  multibody::Simulator sim(model, {});
  std::vector<std::string> overlayFiles;
  for (int i = 0; i < std::min<int>(job.overlays, static_cast<int>(cases.size())); ++i) {
    std::vector<Curve> curves;
    for (size_t m = 0; m < shown; ++m) {
      if (methods[m].method != synth::Method::Surrogate && methods[m].method != synth::Method::Hybrid &&
          methods[m].method != synth::Method::Local)
        continue;
      const auto r = sim.run(cases[static_cast<size_t>(i)].result[m].parameters);
      curves.push_back({methods[m].label + " (" + formatted(cases[static_cast<size_t>(i)].result[m].score) + " " + model.lengthUnit() + ")",
                        r.points.leftCols(2), static_cast<int>(m), {}});
    }
    const std::string name = "case_" + std::to_string(i) + ".svg";
    common::writeFileAtomically((fs::path(job.out) / name).string(),
                               trajectoryOverlay("case " + std::to_string(i) + ": true and estimated trajectories",
                                                 {opt.free_points ? "target path" : "true trajectory", cases[static_cast<size_t>(i)].target, -1, {}},
                                                 opt.free_points == 0, curves, model.lengthUnit()));
    overlayFiles.push_back(name);
    if (job.view) writeCasePage(job, model, opt, methods, shown, cases[static_cast<size_t>(i)], i);
  }

  return overlayFiles;
}

}  // namespace mechsynth::apps
