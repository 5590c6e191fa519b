#include "apps/lambda_sweep.hpp"

#include <filesystem>
#include <iostream>

#include "apps/svg.hpp"
#include "apps/train.hpp"

namespace mechsynth::apps {

std::vector<SweepPoint> trainSweep(const LambdaSweep& s) {
  namespace fs = std::filesystem;
  fs::create_directories(s.dir);
  std::vector<SweepPoint> points;
  for (size_t k = 0; k < s.lambdas.size(); ++k) {
    TrainJob t;
    t.data = s.data;
    t.out = (fs::path(s.dir) / (lambdaLabel(s.lambdas[k]) + ".msnet")).string();
    t.opt.lambda = s.lambdas[k], t.opt.epochs = s.epochs, t.opt.threads = s.threads, t.opt.seed = s.seed;
    t.opt.lr_decay = s.lr_decay;
    t.resume = fs::exists(t.out + ".checkpoint");
    t.progress = s.progress, t.quiet = true;
    std::cerr << "network " << k + 1 << "/" << s.lambdas.size() << ": lambda = " << s.lambdas[k] << ", "
              << s.epochs << " epochs -> " << t.out << "\n";
    const auto history = runTrain(t);
    SweepPoint p;
    p.lambda = s.lambdas[k], p.network = t.out;
    p.val_rmse_mean = history.back().val_rmse_mm, p.val_rmse_median = history.back().val_rmse_median_mm;
    points.push_back(p);
  }
  return points;
}

std::string sweepSvg(const std::vector<SweepPoint>& points) {
  std::vector<double> l, vmean, vmed, cmed, cp90, all;
  for (const auto& p : points) {
    l.push_back(p.lambda), vmean.push_back(p.val_rmse_mean), vmed.push_back(p.val_rmse_median);
    cmed.push_back(p.cases_rmse_median), cp90.push_back(p.cases_rmse_p90);
  }
  for (const auto* v : {&vmean, &vmed, &cmed, &cp90}) all.insert(all.end(), v->begin(), v->end());
  auto [y0, y1] = paddedRange(all);
  const auto [x0, x1] = paddedRange(l, 0.04);
  SvgCanvas svg(x0, x1, std::max(0.0, y0), y1 * 1.25, 720, 460, false);  // headroom for the legend
  const Style vm{"#1f77b4", 2.0, "none", 1.0, "5 3"}, vd{"#1f77b4", 2.0, "none", 1.0, ""},
      cm{"#d62728", 2.0, "none", 1.0, ""}, c9{"#d62728", 1.5, "none", 1.0, "2 2"};
  const std::vector<std::pair<const std::vector<double>*, Style>> curves{{&vmed, vd}, {&vmean, vm}, {&cmed, cm}, {&cp90, c9}};
  for (const auto& [y, st] : curves) {
    svg.polyline(l, *y, st);
    Style dot = st;
    dot.fill = st.stroke, dot.dash = "";
    for (size_t k = 0; k < l.size(); ++k) svg.circle(l[k], (*y)[k], 3, dot);
  }
  svg.legend({{"validation subset, median", vd},
              {"validation subset, mean", vm},
              {"comparison cases, median", cm},
              {"comparison cases, 90th percentile", c9}});
  svg.title("the network alone: trajectory RMSE against the physics weight lambda");
  svg.axisLabels("lambda", "trajectory RMSE [mm]");
  return svg.str();
}

}  // namespace mechsynth::apps
