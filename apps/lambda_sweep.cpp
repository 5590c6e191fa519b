#include "apps/lambda_sweep.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "apps/mpi_ranks.hpp"
#include "apps/svg.hpp"
#include "apps/train.hpp"
#include "mechsynth/common/ranks.hpp"

namespace mechsynth::apps {

namespace {

std::string networkName(const LambdaSweep& s, double lambda, uint64_t seed) {
  return lambdaLabel(lambda) + (s.seeds > 1 ? "_seed" + std::to_string(seed) : std::string()) + ".msnet";
}

SweepSummary::Spread spread(const std::vector<double>& v) {
  SweepSummary::Spread s;
  const double n = static_cast<double>(v.size());
  for (double x : v) s.mean += x / n;
  double ss = 0;
  for (double x : v) ss += (x - s.mean) * (x - s.mean);
  s.sd = v.size() > 1 ? std::sqrt(ss / (n - 1)) : 0.0;
  s.min = *std::min_element(v.begin(), v.end()), s.max = *std::max_element(v.begin(), v.end());
  return s;
}

}  // namespace

std::vector<SweepPoint> trainSweep(const LambdaSweep& s) {
  namespace fs = std::filesystem;
  if (s.seeds < 1) throw std::invalid_argument("the sweep needs at least one seed per lambda");
  const common::Ranks& ranks = worldRanks();
  if (ranks.root()) fs::create_directories(s.dir);
  ranks.all(true);  // the folder is there for every rank
  const size_t count = s.lambdas.size() * static_cast<size_t>(s.seeds);
  // rank r trains networks r, r + N, ...: whole networks, so no batch is cut
  // across ranks and each network is the one a lone process trains
  nlohmann::json mine = nlohmann::json::array();
  for (size_t k = static_cast<size_t>(ranks.rank()); k < count; k += static_cast<size_t>(ranks.size())) {
    const double lambda = s.lambdas[k / static_cast<size_t>(s.seeds)];
    const uint64_t seed = s.seed + k % static_cast<size_t>(s.seeds);
    TrainJob t;
    t.data = s.data;
    t.out = (fs::path(s.dir) / networkName(s, lambda, seed)).string();
    t.opt.lambda = lambda, t.opt.epochs = s.epochs, t.opt.threads = s.threads, t.opt.seed = seed;
    t.opt.lr_decay = s.lr_decay;
    t.opt.ranks = &common::loneProcess();
    t.resume = fs::exists(t.out + ".checkpoint");
    t.progress = s.progress && ranks.root(), t.quiet = true;
    // one write per line: the ranks' lines reach mpirun's stderr whole, not cut into one another
    std::ostringstream line;
    line << (ranks.size() > 1 ? "rank " + std::to_string(ranks.rank()) + ": " : std::string()) << "network " << k + 1
         << "/" << count << ": lambda = " << lambda << ", seed " << seed << ", " << s.epochs << " epochs -> " << t.out
         << "\n";
    std::cerr << line.str() << std::flush;
    const auto history = runTrain(t);
    mine.push_back({{"k", k}, {"network", t.out}, {"val_mean", history.back().val_rmse_mm},
                    {"val_median", history.back().val_rmse_median_mm}});
  }
  // every rank learns every network's last epoch (doubles as text: exact)
  std::vector<SweepPoint> points(count);
  for (const auto& text : ranks.allGatherText(mine.dump(-1, ' ', false, nlohmann::json::error_handler_t::strict)))
    for (const auto& p : nlohmann::json::parse(text)) {
      const size_t k = p["k"];
      SweepPoint& q = points[k];
      q.lambda = s.lambdas[k / static_cast<size_t>(s.seeds)], q.seed = s.seed + k % static_cast<size_t>(s.seeds);
      q.network = p["network"], q.val_rmse_mean = p["val_mean"], q.val_rmse_median = p["val_median"];
    }
  return points;
}

std::vector<SweepSummary> summariseSweep(const std::vector<SweepPoint>& points) {
  std::vector<double> order;
  for (const auto& p : points)
    if (std::find(order.begin(), order.end(), p.lambda) == order.end()) order.push_back(p.lambda);
  std::vector<SweepSummary> out;
  for (double l : order) {
    std::vector<double> vmed, vmean, cmed, cp90;
    for (const auto& p : points)
      if (p.lambda == l)
        vmed.push_back(p.val_rmse_median), vmean.push_back(p.val_rmse_mean), cmed.push_back(p.cases_rmse_median),
            cp90.push_back(p.cases_rmse_p90);
    SweepSummary s;
    s.lambda = l, s.networks = static_cast<int>(vmed.size());
    s.val_rmse_median = spread(vmed), s.val_rmse_mean = spread(vmean);
    s.cases_rmse_median = spread(cmed), s.cases_rmse_p90 = spread(cp90);
    out.push_back(s);
  }
  return out;
}

std::string sweepSvg(const std::vector<SweepPoint>& points, const std::string& unit) {
  const auto sums = summariseSweep(points);
  using Measure = SweepSummary::Spread SweepSummary::*;
  const std::vector<std::pair<Measure, double SweepPoint::*>> measures{
      {&SweepSummary::val_rmse_median, &SweepPoint::val_rmse_median},
      {&SweepSummary::val_rmse_mean, &SweepPoint::val_rmse_mean},
      {&SweepSummary::cases_rmse_median, &SweepPoint::cases_rmse_median},
      {&SweepSummary::cases_rmse_p90, &SweepPoint::cases_rmse_p90}};
  std::vector<double> l, all;
  for (const auto& s : sums) l.push_back(s.lambda);
  for (const auto& p : points)
    for (const auto& [m, f] : measures) all.push_back(p.*f);
  for (const auto& s : sums)
    for (const auto& [m, f] : measures) all.push_back((s.*m).mean + (s.*m).sd), all.push_back((s.*m).mean - (s.*m).sd);
  auto [y0, y1] = paddedRange(all);
  const auto [x0, x1] = paddedRange(l, 0.04);
  SvgCanvas svg(x0, x1, std::max(0.0, y0), y1 * 1.25, 720, 460, false);  // headroom for the legend
  const std::vector<Style> styles{{"#1f77b4", 2.0, "none", 1.0, ""}, {"#1f77b4", 2.0, "none", 1.0, "5 3"},
                                  {"#d62728", 2.0, "none", 1.0, ""}, {"#d62728", 1.5, "none", 1.0, "2 2"}};
  const double nudge = 0.006 * (x1 - x0);  // the four bars at one lambda side by side
  for (size_t c = 0; c < measures.size(); ++c) {
    const auto& [m, f] = measures[c];
    const double dx = (static_cast<double>(c) - 1.5) * nudge;
    std::vector<double> xs, ys;
    for (const auto& s : sums) xs.push_back(s.lambda + dx), ys.push_back((s.*m).mean);
    svg.polyline(xs, ys, styles[c]);
    Style bar = styles[c], dot = styles[c];
    bar.dash = "", bar.width = 1.2, dot.fill = styles[c].stroke, dot.dash = "";
    for (const auto& s : sums)
      if ((s.*m).sd > 0) svg.polyline({s.lambda + dx, s.lambda + dx}, {(s.*m).mean - (s.*m).sd, (s.*m).mean + (s.*m).sd}, bar);
    for (const auto& p : points) svg.circle(p.lambda + dx, p.*f, 2, dot);
  }
  const int seeds = sums.empty() ? 1 : sums.front().networks;
  const std::string over = seeds > 1 ? " (mean of " + std::to_string(seeds) + " seeds, bar: 1 sd)" : std::string();
  svg.legend({{"validation subset, median" + over, styles[0]},
              {"validation subset, mean", styles[1]},
              {"comparison cases, median", styles[2]},
              {"comparison cases, 90th percentile", styles[3]}});
  svg.title("the network alone: trajectory RMSE against the physics weight lambda");
  svg.axisLabels("lambda", "trajectory RMSE [" + unit + "]");
  return svg.str();
}

}  // namespace mechsynth::apps
