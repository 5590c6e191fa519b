#include "mechsynth/synth/synthesis/path_network.hpp"

#include <algorithm>
#include <numeric>
#include <random>
#include <stdexcept>

#include "mechsynth/common/errors.hpp"
#include "mechsynth/common/job_runner.hpp"
#include "mechsynth/common/progress.hpp"
#include "mechsynth/multibody/integrator/simulator.hpp"
#include "mechsynth/surrogate/trainer.hpp"
#include "mechsynth/synth/synthesis/model_identity.hpp"
#include "mechsynth/synth/synthesis/path_descriptor.hpp"

namespace mechsynth::synth {

namespace {

// A variable the placement fits (a rotation or scale counts only with the shift: PlacementFreedom).
bool isPlacing(const Placement& pl, int variable) {
  const PlacementFreedom f = pl.freedom();
  return (f.shift && (variable == pl.shift_x || variable == pl.shift_y)) || (f.rotate && variable == pl.angle);
}

// One design's views: its random draw (redrawn until it completes the cycle)
// from its own stream, so the set does not depend on the thread count; with
// `whole`, the frames of its whole cycle too (the views are drawn after, so
// the design is the same either way).
PathDesign drawDesign(multibody::Simulator& sim, const multibody::Model& model, const PathTrainingOptions& o,
                      const PlacementFreedom& freedom, uint64_t i, bool whole) {
  std::mt19937_64 rng(o.seed * 0x9e3779b97f4a7c15ULL + i);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  PathDesign d;
  multibody::SimulationResult r;
  const auto& par = model.parameters();
  for (int tries = 0;; ++tries) {
    if (tries == 1000) throw std::invalid_argument("no design in 1000 random draws completes the cycle");
    d.params.resize(par.size());
    for (size_t k = 0; k < par.size(); ++k) d.params[k] = par[k].lower + u(rng) * (par[k].upper - par[k].lower);
    sim.run(d.params, r);
    if (r.summary.ok() && r.points.rows() >= 4) break;
  }
  // the cycle's samples but the last (the first again)
  const auto S = static_cast<int>(r.points.rows()) - 1;
  if (whole) {
    try {
      d.whole = describePath(std::span<const double>(r.points.col(0).data(), static_cast<size_t>(S)),
                             std::span<const double>(r.points.col(1).data(), static_cast<size_t>(S)), freedom, o.samples);
    } catch (const std::invalid_argument&) {
      // a design that barely moves: nothing to retrieve it by
    }
  }
  std::vector<int> rows(static_cast<size_t>(S));
  std::iota(rows.begin(), rows.end(), 0);
  for (int v = 0; v < o.views; ++v) {
    const int n = std::min(S, std::uniform_int_distribution<int>(o.points_min, o.points_max)(rng));
    // n distinct samples, in order along the cycle (a partial Fisher-Yates)
    for (int k = 0; k < n; ++k) std::swap(rows[static_cast<size_t>(k)], rows[static_cast<size_t>(std::uniform_int_distribution<int>(k, S - 1)(rng))]);
    std::vector<int> at(rows.begin(), rows.begin() + n);
    std::sort(at.begin(), at.end());
    std::vector<double> x, y;
    for (int k : at) x.push_back(r.points(k, 0)), y.push_back(r.points(k, 1));
    try {
      for (auto& view : describePath(x, y, freedom, o.samples)) d.views.push_back(std::move(view));
    } catch (const std::invalid_argument&) {
      // points that do not span a curve (a design that barely moves): no view
    }
  }
  return d;
}

}  // namespace

bool PathTrainingOptions::isValid(std::string* why) const {
  if (designs < 1 || views < 0 || threads < 1)
    return common::invalid(why, "designs and threads must be positive, views not negative (0: the whole cycle only)");
  if (points_min < 3 || points_max < points_min) return common::invalid(why, "points per view: 3 <= min <= max");
  if (samples < 8) return common::invalid(why, "the descriptor needs at least 8 samples");
  if (mixture < 0 || cvae < 0 || (mixture > 0 && cvae > 0))
    return common::invalid(why, "a mixture or a CVAE, not both, and neither of negative size");
  return true;
}

PathDesigns drawPathDesigns(const multibody::Model& model, const PathTrainingOptions& o, bool whole) {
  if (std::string why; !o.isValid(&why)) throw std::invalid_argument(why);
  PathDesigns set;
  std::vector<int> index(static_cast<size_t>(model.np()));
  std::iota(index.begin(), index.end(), 0);
  {
    // the placement, found at the first design that completes the cycle
    multibody::Simulator sim(model, {});
    PathTrainingOptions one = o;
    one.views = 0;
    const PathDesign first = drawDesign(sim, model, one, {}, 0, false);
    const CurveOf curveOf = [&](std::span<const double> x, Eigen::MatrixXd& c) {
      const multibody::SimulationResult r = sim.run(x);
      if (!r.summary.ok()) return false;
      c = r.points.leftCols(2);
      return true;
    };
    set.placement = detectPlacement(model, index, first.params, curveOf, first.params);
  }
  const PlacementFreedom freedom = set.placement.freedom();
  for (int k = 0; k < model.np(); ++k) {
    if (isPlacing(set.placement, k)) continue;
    set.shape.push_back(k);
    set.sized.push_back(freedom.scale && std::count(set.placement.scaled.begin(), set.placement.scaled.end(), k) > 0);
  }
  if (set.shape.empty()) throw std::invalid_argument("every design variable places the motion: there is no shape to predict");
  // the designs, in parallel, each from its own stream
  set.designs.resize(static_cast<size_t>(o.designs));
  common::ProgressBar bar(whole && o.views == 0 ? "path index" : "path training set", o.designs, o.progress);
  common::runJob(o.designs, {nullptr, o.threads, &bar}, [&] {
    return [&, sim = multibody::Simulator(model, {})](int64_t i) mutable {
      set.designs[static_cast<size_t>(i)] = drawDesign(sim, model, o, freedom, static_cast<uint64_t>(i) + 1, whole);
    };
  });
  return set;
}

PathTrainingSet makePathTrainingSet(const multibody::Model& model, const PathTrainingOptions& o) {
  const PathDesigns drawn = drawPathDesigns(model, o, false);
  const std::vector<int>& shape = drawn.shape;
  PathTrainingSet set;
  set.placement = drawn.placement;
  const PlacementFreedom freedom = set.placement.freedom();
  surrogate::SurrogateModel& net = set.network;
  net.path = surrogate::PathReading{freedom.shift, freedom.rotate, freedom.scale, 1.0, drawn.sized};
  for (int k : shape) net.names.push_back(model.parameters()[static_cast<size_t>(k)].name);
  // every view's outputs: its design's shape, the sized as proportions of their total
  std::vector<double> perSize;  // that total over the view's size
  set.data = surrogate::MemoryTrainingData(2 * o.samples, static_cast<int>(shape.size()));
  net.lower.assign(shape.size(), 1e300), net.upper.assign(shape.size(), -1e300);
  std::vector<double> out(shape.size());
  for (const PathDesign& d : drawn.designs) {
    double total = 0;
    for (size_t j = 0; j < shape.size(); ++j)
      if (net.path->sized[j]) total += std::abs(d.params[static_cast<size_t>(shape[j])]);
    if (freedom.scale && !(total > 0)) continue;  // no shape to scale
    for (size_t j = 0; j < shape.size(); ++j) {
      out[j] = d.params[static_cast<size_t>(shape[j])] / (net.path->sized[j] ? total : 1.0);
      net.lower[j] = std::min(net.lower[j], out[j]), net.upper[j] = std::max(net.upper[j], out[j]);
    }
    for (const PathDescriptor& v : d.views) set.data.add(v.points.data(), out.data()), perSize.push_back(total / v.size);
  }
  if (set.data.size() == 0) throw std::invalid_argument("no design's points span a curve");
  for (size_t j = 0; j < shape.size(); ++j) {
    if (!net.path->sized[j]) {
      const auto& par = model.parameters()[static_cast<size_t>(shape[j])];
      net.lower[j] = par.lower, net.upper[j] = par.upper;
      continue;
    }
    const double pad = 0.01 * std::max(net.upper[j] - net.lower[j], 1e-12);
    net.lower[j] -= pad, net.upper[j] += pad;
  }
  if (freedom.scale) {
    std::nth_element(perSize.begin(), perSize.begin() + static_cast<std::ptrdiff_t>(perSize.size() / 2), perSize.end());
    net.path->scale_per_size = perSize[perSize.size() / 2];
  }
  net.model_identity = modelIdentity(model);
  net.arch.steps = o.samples;
  if (o.mixture > 0 && o.cvae > 0) throw std::invalid_argument("a network is a mixture or a CVAE, not both");
  net.mixture = o.mixture;
  net.arch.outputs = o.mixture > 0 ? net.mixtureHead().outputs()
                     : o.cvae > 0  ? surrogate::kCvaeFeatures
                                   : static_cast<int>(shape.size());
  net.net = surrogate::paperNetwork<float>(net.arch);
  if (o.cvae > 0) net.makeCvae({o.cvae, 64, 8});
  return set;
}

PathEstimates pathEstimates(const surrogate::SurrogateModel& net, const multibody::Model& model,
                            const std::vector<int>& index, std::span<const double> lower, std::span<const double> upper,
                            std::span<const double> x, std::span<const double> y) {
  if (!net.path) throw std::invalid_argument("the network reads timed trajectories, not paths (train one with `mechsynth train-paths`)");
  const surrogate::PathReading& pr = *net.path;
  std::vector<size_t> slot;  // per output, its design variable
  for (const auto& name : net.names) {
    size_t k = 0;
    while (k < index.size() && model.parameters()[static_cast<size_t>(index[k])].name != name) ++k;
    if (k == index.size()) throw std::invalid_argument("the network predicts '" + name + "', which the design does not vary");
    slot.push_back(k);
  }
  PathEstimates e;
  e.spread.assign(index.size(), 0.0);
  for (const PathDescriptor& d : describePath(x, y, {pr.shift, pr.rotate, pr.scale}, net.arch.steps)) {
    for (const std::vector<double>& p : surrogate::predictCandidates(net, d.points.data())) {
      std::vector<double> v(index.size());
      for (size_t k = 0; k < v.size(); ++k) v[k] = 0.5 * (lower[k] + upper[k]);
      for (size_t j = 0; j < slot.size(); ++j) {
        const double unit = pr.sized[j] ? pr.scale_per_size * d.size : 1.0;
        v[slot[j]] = std::clamp(p[j] * unit, lower[slot[j]], upper[slot[j]]);
        e.spread[slot[j]] = (net.upper[j] - net.lower[j]) * unit;
      }
      e.designs.push_back(std::move(v));
    }
  }
  return e;
}

}  // namespace mechsynth::synth
