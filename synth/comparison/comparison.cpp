#include "mechsynth/synth/comparison/comparison.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "mechsynth/common/job_runner.hpp"
#include "mechsynth/common/progress.hpp"
#include "mechsynth/synth/synthesis/cognates.hpp"
#include "mechsynth/synth/synthesis/distinct_mechanisms.hpp"
#include "mechsynth/synth/synthesis/path_alignment.hpp"
#include "mechsynth/common/byte_codec.hpp"
#include "mechsynth/common/errors.hpp"

namespace mechsynth::synth {

namespace {

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto i = static_cast<size_t>(pos);
  const double f = pos - static_cast<double>(i);
  return i + 1 < v.size() && f > 0 ? v[i] * (1 - f) + v[i + 1] * f : v[i];  // f > 0: an infinite neighbour stays out
}

/// The design p's output at n sorted random instants of the cycle [t0, t1) (distinct by 1e-6 of it).
Eigen::MatrixXd pathAt(const multibody::Model& model, const std::vector<double>& p, int n, std::mt19937_64& rng) {
  const auto& sp = model.span();
  std::vector<double> at;
  while (static_cast<int>(at.size()) < n) {
    at.clear();
    for (int k = 0; k < n; ++k) at.push_back(std::uniform_real_distribution<double>(sp.t0, sp.t1)(rng));
    std::sort(at.begin(), at.end());
    bool distinct = at.front() > sp.t0 + 1e-6 * (sp.t1 - sp.t0);
    for (size_t k = 1; k < at.size(); ++k) distinct &= at[k] - at[k - 1] > 1e-6 * (sp.t1 - sp.t0);
    if (!distinct) at.clear();
  }
  multibody::SimulatorOptions o;
  o.times = {sp.t0};
  o.times.insert(o.times.end(), at.begin(), at.end());
  multibody::Simulator sim(model, o);
  const multibody::SimulationResult r = sim.run(p);
  return r.points.bottomRows(n).leftCols(2);
}


// A result as bytes (doubles bit for bit, NaN included) and back: what ranks exchange.
void put(common::ByteWriter& w, const std::vector<double>& v) {
  w.value<uint64_t>(v.size());
  for (double x : v) w.value(x);
}
std::vector<double> getVector(common::ByteReader& r) {
  std::vector<double> v(static_cast<size_t>(r.value<uint64_t>()));
  for (double& x : v) x = r.value<double>();
  return v;
}
void put(common::ByteWriter& w, const SynthesisResult& s) {
  w.string(s.method), w.string(s.algorithm), w.string(s.termination), w.string(s.singular_cause);
  w.value(static_cast<int32_t>(s.stop));
  put(w, s.design), put(w, s.parameters), put(w, s.instants);
  for (double x : {s.objective, s.score, s.rmse, s.sse, s.order_excess, s.wall_s}) w.value(x);
  w.value(static_cast<int64_t>(s.reached)), w.value(static_cast<int64_t>(s.simulator_calls));
  w.value(static_cast<uint8_t>(s.singular));
  w.value(static_cast<int32_t>(s.candidates)), w.value(static_cast<int32_t>(s.candidates_complete));
  w.value<uint64_t>(s.solutions.size());
  for (const Solution& e : s.solutions)
    put(w, e.design), put(w, e.parameters), put(w, e.instants), w.value(e.rmse), w.value(static_cast<int32_t>(e.descents)),
        w.value(static_cast<uint8_t>(e.singular));
}
SynthesisResult getResult(common::ByteReader& r) {
  SynthesisResult s;
  s.method = r.string(), s.algorithm = r.string(), s.termination = r.string(), s.singular_cause = r.string();
  s.stop = static_cast<SynthesisStop>(r.value<int32_t>());
  s.design = getVector(r), s.parameters = getVector(r), s.instants = getVector(r);
  for (double* x : {&s.objective, &s.score, &s.rmse, &s.sse, &s.order_excess, &s.wall_s}) *x = r.value<double>();
  s.reached = static_cast<long>(r.value<int64_t>()), s.simulator_calls = static_cast<long>(r.value<int64_t>());
  s.singular = r.value<uint8_t>() != 0;
  s.candidates = r.value<int32_t>(), s.candidates_complete = r.value<int32_t>();
  s.solutions.resize(static_cast<size_t>(r.value<uint64_t>()));
  for (Solution& e : s.solutions) {
    e.design = getVector(r), e.parameters = getVector(r), e.instants = getVector(r);
    e.rmse = r.value<double>(), e.descents = r.value<int32_t>(), e.singular = r.value<uint8_t>() != 0;
  }
  return s;
}

// Per result, the Chamfer distance of its design's whole cycle to the truth's.
std::vector<double> cycleChamfers(const multibody::Model& model, const CaseResult& c) {
  multibody::Simulator sim(model, {});
  const Eigen::MatrixXd truth = sim.run(c.truth).points.leftCols(2);
  std::vector<double> d;
  for (const SynthesisResult& r : c.result) {
    const multibody::SimulationResult run = sim.run(r.parameters);
    d.push_back(run.summary.ok() ? chamferDistance(run.points.leftCols(2), truth) : std::numeric_limits<double>::infinity());
  }
  return d;
}

}  // namespace

std::vector<std::vector<double>> exactDesigns(const multibody::Model& model, const CaseResult& c, size_t method) {
  std::vector<std::vector<double>> exact;
  for (const Solution& s : c.result[method].solutions)
    if (!s.singular && s.rmse <= 1e-6 * c.size) exact.push_back(s.parameters);
  return distinctDesigns(model, exact, 0.01 * c.size);
}

namespace {

// Per result, its distinct mechanisms at the target (CaseResult::exact_found).
void countExact(const multibody::Model& model, CaseResult& c) {
  for (size_t m = 0; m < c.result.size(); ++m) {
    const ExactSolutions n = countExactSolutions(model, exactDesigns(model, c, m), 0.01 * c.size);
    c.exact_found.push_back(n.found), c.exact_with_cognates.push_back(n.with_cognates);
  }
}

// Every rank's cases' results to every rank (rank r ran cases r, r + R, ...).
void shareResults(const common::Ranks& ranks, std::vector<CaseResult>& cases) {
  const auto R = static_cast<size_t>(ranks.size()), me = static_cast<size_t>(ranks.rank());
  common::ByteWriter w;
  for (size_t i = me; i < cases.size(); i += R) {
    w.value<uint64_t>(cases[i].result.size());
    for (const auto& res : cases[i].result) put(w, res);
    put(w, cases[i].chamfer), put(w, cases[i].exact_found), put(w, cases[i].exact_with_cognates);
  }
  const std::vector<std::string> all = ranks.allGatherText(w.bytes());
  for (size_t q = 0; q < R; ++q) {
    if (q == me) continue;
    common::ByteReader r(all[q], 0, all[q].size(), "rank " + std::to_string(q) + "'s results");
    for (size_t i = q; i < cases.size(); i += R) {
      cases[i].result.resize(static_cast<size_t>(r.value<uint64_t>()));
      for (auto& res : cases[i].result) res = getResult(r);
      cases[i].chamfer = getVector(r);
      cases[i].exact_found = getVector(r), cases[i].exact_with_cognates = getVector(r);
    }
  }
}

}  // namespace

bool ComparisonOptions::isValid(std::string* why) const {
  if (cases < 1 || threads < 1) return common::invalid(why, "cases and threads must be positive");
  if (free_points != 0 && free_points < 3) return common::invalid(why, "an untimed case needs at least 3 points");
  if (!(std::isfinite(noise) && noise >= 0)) return common::invalid(why, "the noise must be finite and not negative");
  if (std::string s; !solver.isValid(&s)) return common::invalid(why, s);
  return true;
}

std::vector<CaseResult> runComparison(const multibody::Model& model, const std::vector<ComparedMethod>& methods,
                                      const ComparisonOptions& o) {
  if (std::string why; !o.isValid(&why)) throw std::invalid_argument("comparison options: " + why);
  const DesignSpace design = DesignSpace::all(model);
  // the cases: uniform draws in the ranges (off any grid), kept if they complete the motion
  std::vector<CaseResult> cases;
  {
    std::mt19937_64 rng(o.seed), noise(o.seed ^ 0x6e6f697365ULL);
    multibody::Simulator sim(model, {});
    multibody::SimulationResult r;
    while (static_cast<int>(cases.size()) < o.cases) {
      std::vector<double> p(design.base);
      for (size_t k = 0; k < design.index.size(); ++k)
        p[static_cast<size_t>(design.index[k])] = std::uniform_real_distribution<double>(design.lower[k], design.upper[k])(rng);
      sim.run(p, r);
      if (!r.summary.ok()) continue;
      CaseResult c;
      c.truth = p;
      c.target = r.points.leftCols(2);
      if (o.free_points > 0) c.target = pathAt(model, p, o.free_points, rng);
      else c.twin = timedCognateInFamily(model, p);
      const Eigen::RowVector2d mean = c.target.colwise().mean();
      c.size = std::sqrt((c.target.rowwise() - mean).rowwise().squaredNorm().mean());
      if (o.noise > 0) {
        std::normal_distribution<double> g(0.0, o.noise_relative ? o.noise * c.size : o.noise);
        for (Eigen::Index k = 0; k < c.target.size(); ++k) c.target.data()[k] += g(noise);
      }
      cases.push_back(std::move(c));
    }
  }
  const auto& sp = model.span();
  TargetPoints proto;
  for (int k = 0; k < sp.samples; ++k) proto.t.push_back(sp.t0 + (sp.t1 - sp.t0) * k / (sp.samples - 1));
  // this rank's cases: r, r + R, ... (all of them alone)
  const common::Ranks& ranks = o.ranks ? *o.ranks : common::loneProcess();
  const int R = ranks.size();
  common::ProgressBar bar(R == 1 ? "comparing" : "comparing (rank 0's share)",
                          common::itemsOfRank(o.cases, ranks.rank(), R), o.progress && ranks.root());
  common::runJob(o.cases, {&ranks, o.threads, &bar}, [&] {
    return [&](int64_t i) {
      CaseResult& c = cases[static_cast<size_t>(i)];
      TargetPoints t = proto;
      if (o.free_points > 0) t.t.clear(), t.timed = false;
      for (Eigen::Index k = 0; k < c.target.rows(); ++k) t.x.push_back(c.target(k, 0)), t.y.push_back(c.target(k, 1));
      TrajectoryObjective f(model, design, t);
      f.require(o.requirements);
      for (const auto& meth : methods) {
        SolverOptions so = o.solver;
        so.seed = o.seed + static_cast<uint64_t>(i);
        c.result.push_back(synthesise(f, meth.method, so, meth.network, meth.index, meth.nearest));
      }
      if (o.free_points > 0) c.chamfer = cycleChamfers(model, c), countExact(model, c);
    };
  });
  if (R > 1) shareResults(ranks, cases);
  return cases;
}

MethodStats summarise(const std::vector<CaseResult>& cases, size_t method, const std::string& label) {
  MethodStats s;
  s.label = label;
  std::vector<double> rmse, perr, calls, ms, chamfer, found, cognates;
  double several = 0;
  double candidates = 0, complete = 0;
  for (const auto& c : cases) {
    candidates += c.result[method].candidates, complete += c.result[method].candidates_complete;
    if (method < c.chamfer.size()) chamfer.push_back(c.chamfer[method]);
    if (method < c.exact_found.size())
      found.push_back(c.exact_found[method]), cognates.push_back(c.exact_with_cognates[method]),
          several += c.exact_found[method] >= 2;
    const SynthesisResult& r = c.result[method];
    rmse.push_back(r.score);  // a singular design ranks by its penalty
    auto error = [&](const std::vector<double>& truth) {
      double e = 0;
      for (size_t k = 0; k < truth.size(); ++k) e += std::abs(r.parameters[k] - truth[k]);
      return e / static_cast<double>(truth.size());
    };
    perr.push_back(c.twin ? std::min(error(c.truth), error(*c.twin)) : error(c.truth));
    calls.push_back(static_cast<double>(r.simulator_calls));
    ms.push_back(r.wall_s * 1e3);
    s.under_001 += r.score < 0.01 && !r.singular, s.under_1 += r.score < 1.0 && !r.singular, s.singular += r.singular;
    s.under_relative += r.score <= 1e-6 * c.size && !r.singular;
  }
  const auto n = static_cast<double>(cases.size());
  s.under_001 /= n, s.under_1 /= n, s.singular /= n, s.under_relative /= n;
  s.rmse_median = quantile(rmse, 0.5), s.rmse_p90 = quantile(rmse, 0.9), s.rmse_max = quantile(rmse, 1.0);
  s.param_error_median = quantile(perr, 0.5);
  s.calls_median = quantile(calls, 0.5), s.ms_median = quantile(ms, 0.5);
  if (candidates > 0) s.candidates_complete = complete / candidates;
  if (!found.empty())
    s.exact_found_median = quantile(found, 0.5), s.with_cognates_median = quantile(cognates, 0.5),
    s.two_or_more = several / static_cast<double>(found.size());
  if (!chamfer.empty()) s.chamfer_median = quantile(chamfer, 0.5), s.chamfer_p90 = quantile(chamfer, 0.9);
  for (double v : ms) s.ms_mean += v / n;
  return s;
}

}  // namespace mechsynth::synth
