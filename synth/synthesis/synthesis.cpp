#include "synth/synthesis/synthesis.hpp"

#include <nlopt.hpp>

#include <Eigen/Cholesky>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <functional>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>

#include "common/bounded_read.hpp"
#include "synth/synthesis/minima.hpp"
#include "synth/synthesis/model_identity.hpp"
#include "synth/synthesis/path_index.hpp"
#include "synth/synthesis/trajectory_index.hpp"
#include "synth/synthesis/path_network.hpp"
#include "multibody/format/linkage_lexer.hpp"
#include "multibody/model/geometry.hpp"
#include "surrogate/trainer.hpp"

namespace mechsynth::synth {

namespace {

using Clock = std::chrono::steady_clock;

}  // namespace

DesignSpace DesignSpace::all(const multibody::Model& m) {
  DesignSpace d;
  for (int k = 0; k < m.np(); ++k) {
    const auto& p = m.parameters()[static_cast<size_t>(k)];
    d.index.push_back(k), d.lower.push_back(p.lower), d.upper.push_back(p.upper), d.base.push_back(p.nominal);
  }
  return d;
}

std::vector<double> DesignSpace::full(std::span<const double> x) const {
  std::vector<double> p = base;
  for (size_t k = 0; k < index.size(); ++k) p[static_cast<size_t>(index[k])] = x[k];
  return p;
}

std::vector<double> DesignSpace::centre() const {
  std::vector<double> c(index.size());
  for (size_t k = 0; k < c.size(); ++k) c[k] = 0.5 * (lower[k] + upper[k]);
  return c;
}

TrajectoryObjective::TrajectoryObjective(const multibody::Model& model, DesignSpace design, TargetPoints target,
                                         double tol, double coarse_tol)
    : model_(model), design_(std::move(design)), target_(std::move(target)) {
  multibody::SimulatorOptions o = multibody::SimulatorOptions::outputsOnly();
  o.rtol = tol;  // atol: rtol times the model's size
  const auto& sp = model_.span();
  if (!target_.timed) {
    setUpPath(o, tol, coarse_tol);
    return;
  }
  if (target_.t.front() < sp.t0 - 1e-12 || target_.t.back() > sp.t1 + 1e-12)
    throw std::invalid_argument("target times must lie in the model's span [" + std::to_string(sp.t0) + ", " +
                                std::to_string(sp.t1) + "] s");
  // the motion starts from the assembly at t0: simulate from there
  skip_ = target_.t.front() > sp.t0 + 1e-12 ? 1 : 0;
  if (skip_) o.times.push_back(sp.t0);
  o.times.insert(o.times.end(), target_.t.begin(), target_.t.end());
  if (o.times.size() < 2) o.times.push_back(sp.t1);
  target_.dense = target_.t.size() == static_cast<size_t>(sp.samples) && std::abs(target_.t.front() - sp.t0) < 1e-9 &&
                  std::abs(target_.t.back() - sp.t1) < 1e-9;
  makeSimulators(o, tol, coarse_tol);
}

// The scoring simulators (plain and with the design's sensitivities) and,
// when coarse_tol is looser, the exploring ones; then the penalty.
void TrajectoryObjective::makeSimulators(multibody::SimulatorOptions o, double tol, double coarse_tol) {
  plain_ = std::make_unique<multibody::Simulator>(model_, o);
  o.sensitivities = true;
  for (int k : design_.index) o.sens_parameters.push_back(model_.parameters()[static_cast<size_t>(k)].name);
  sens_ = std::make_unique<multibody::Simulator>(model_, o);
  if (coarse_tol > tol) {
    o.rtol = coarse_tol;
    coarseSens_ = std::make_unique<multibody::Simulator>(model_, o);
    o.sensitivities = false;
    coarsePlain_ = std::make_unique<multibody::Simulator>(model_, o);
  }
  setPenalty();
}

void TrajectoryObjective::setPenalty() {
  // a point not reached costs as much as being a whole design range away
  double span = 0;
  for (size_t k = 0; k < design_.index.size(); ++k) span = std::max(span, design_.upper[k] - design_.lower[k]);
  penalty_ = std::max(1.0, span * span);
}

// A path: the instants are variables after the parameters; the simulators
// record the bodies (the point's velocity is dE/dtau) at instants each
// evaluation sets.
void TrajectoryObjective::setUpPath(multibody::SimulatorOptions o, double tol, double coarse_tol) {
  const auto& sp = model_.span();
  const int n = static_cast<int>(target_.size());
  timing_ = FreeTiming{n, sp.t0, sp.t1 - sp.t0};
  // the first instant is periodic: a box of three cycles keeps a bound from
  // holding it where the optimum lies just across the cycle's start
  const double T = sp.t1 - sp.t0;
  design_.lower.push_back(sp.t0 - T), design_.upper.push_back(sp.t1 + T);
  for (int i = 1; i < n; ++i) design_.lower.push_back(0.0), design_.upper.push_back(sp.t1 - sp.t0);
  const multibody::PointIndex out = model_.outputs().front();
  for (size_t b = 1; b < model_.bodies().size(); ++b) {
    const int att = model_.attachment(multibody::BodyIndex(static_cast<int>(b)), out);
    if (att < 0) continue;
    out_body_ = static_cast<int>(b) - 1;
    out_att_ = att;
    break;  // the first moving body that carries it, as the simulator records the outputs
  }
  samples_ = std::make_unique<multibody::Simulator>(model_, o);  // the model's span and samples
  o.record_bodies = true;
  o.step_to_outputs = true;  // the points' errors smooth in the instants and the design, to the end of a descent
  o.times = {sp.t0, sp.t1};
  makeSimulators(o, tol, coarse_tol);
}

bool TrajectoryObjective::evaluatePath(std::span<const double> x, bool derivatives) {
  ++calls_;
  const size_t np = design_.index.size();
  const FreeTiming& ft = *timing_;
  const auto K = static_cast<Eigen::Index>(ft.points);
  const std::vector<double> tau = ft.instants(x.subspan(np));
  wrapped_.resize(tau.size());
  for (size_t i = 0; i < tau.size(); ++i) wrapped_[i] = ft.wrap(tau[i]);
  // The output instants: t0, the points' instants in time order (coinciding ones shared), the cycle's end.
  std::vector<size_t> order(tau.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return wrapped_[a] < wrapped_[b]; });
  const double t1 = ft.t0 + ft.period, close = 1e-12 * ft.period;
  std::vector<double> times{ft.t0};
  std::vector<Eigen::Index> row(tau.size());
  for (size_t i : order) {
    const double w = std::min(wrapped_[i], t1);
    if (w - times.back() > close) times.push_back(w);
    row[i] = static_cast<Eigen::Index>(times.size()) - 1;
  }
  if (t1 - times.back() > close) times.push_back(t1);
  else times.back() = t1;
  multibody::Simulator& sim = simulator(derivatives);
  sim.setOutputTimes(times);
  const std::vector<double> p = design_.full(x);
  sim.run(p, r_);
  const auto g = multibody::evaluateGeometry<double>(model_, std::span<const double>(p));
  const Eigen::Index reached = r_.points.rows();
  const Eigen::Index n = static_cast<Eigen::Index>(design_.size());
  const int rows = requirementRows();
  err_.setZero(2 * K + 1 + rows);
  if (derivatives) jac_.setZero(2 * K + 1 + rows, n);
  if (rows) requirements(x, err_.data() + 2 * K + 1, derivatives ? &jac_ : nullptr, 2 * K + 1);
  reached_ = 0;
  sse_ = 0;
  const double L = model_.lengthScale();
  for (Eigen::Index i = 0; i < K; ++i) {
    const Eigen::Index k = row[static_cast<size_t>(i)];
    if (k >= reached) continue;
    ++reached_;
    err_(2 * i) = r_.points(k, 0) - target_.x[static_cast<size_t>(i)];
    err_(2 * i + 1) = r_.points(k, 1) - target_.y[static_cast<size_t>(i)];
    sse_ += err_.segment<2>(2 * i).squaredNorm();
    if (!derivatives) continue;
    for (size_t j = 0; j < np; ++j)
      jac_(2 * i, static_cast<Eigen::Index>(j)) = r_.dpoints[j](k, 0),
      jac_(2 * i + 1, static_cast<Eigen::Index>(j)) = r_.dpoints[j](k, 1);
    // dE/dtau: the point's velocity, v_b + omega perp(A s)
    const Eigen::Index c = 3 * out_body_;
    const double phi = r_.q(k, c + 2), w = r_.v(k, c + 2);
    const auto& sa = g.s[static_cast<size_t>(out_att_)];
    const double ax = std::cos(phi) * sa.x() - std::sin(phi) * sa.y();
    const double ay = std::sin(phi) * sa.x() + std::cos(phi) * sa.y();
    const double vx = r_.v(k, c) - w * ay;
    const double vy = r_.v(k, c + 1) + w * ax;
    for (Eigen::Index m = 0; m <= i; ++m)  // tau_i = tau_1 + g_1 + ... + g_i
      jac_(2 * i, static_cast<Eigen::Index>(np) + m) = vx, jac_(2 * i + 1, static_cast<Eigen::Index>(np) + m) = vy;
  }
  // the order: every point within one cycle
  order_excess_ = ft.orderExcess(x.subspan(np));
  err_(2 * K) = L * order_excess_ / ft.period;
  if (derivatives && order_excess_ > 0.0)
    for (Eigen::Index m = 1; m < K; ++m) jac_(2 * K, static_cast<Eigen::Index>(np) + m) = L / ft.period;
  // The instants wrap around the cycle: a design that cannot complete it
  // (stops at a dead centre after the last point) repeats no motion.
  complete_ = reached_ == K && r_.summary.ok();
  return complete_;
}

void TrajectoryObjective::requireGrashofCrank() {
  DesignRequirements q = asked_;
  q.grashof_crank = true;
  require(q);
}

void TrajectoryObjective::require(const DesignRequirements& q) {
  if (q.any() && !four_bar_) {
    four_bar_ = fourBarShape(model_);
    if (!four_bar_)
      throw std::invalid_argument("these requirements need a four-bar (three moving bodies, four revolutes, a driven "
                                  "crank pinned to ground)");
    travel_ = crankTravel(model_, *four_bar_);
  }
  if (q.min_transmission_deg && !(*q.min_transmission_deg >= 0.0 && *q.min_transmission_deg < 90.0))
    throw std::invalid_argument("min-transmission: an angle in [0, 90) deg");
  if (q.grashof_margin && !(*q.grashof_margin >= 0.0 && *q.grashof_margin < 2.0))
    throw std::invalid_argument("grashof-margin: a share of the longest link in [0, 2)");
  asked_ = q;
}

void TrajectoryObjective::requirements(std::span<const double> x, double* r, Eigen::MatrixXd* J, Eigen::Index row) const {
  const std::vector<double> p = design_.full(x);
  const std::vector<int> sens = J ? design_.index : std::vector<int>{};
  // each requirement as quantities e_k <= 0 where it holds, their derivatives de, and a weight
  std::vector<std::pair<double, Eigen::RowVectorXd>> excess;
  std::vector<double> weight;
  Eigen::MatrixXd dl, de;
  const FourBarLinks l = fourBarLinks(model_, *four_bar_, p, sens, J ? &dl : nullptr);
  const auto ns = static_cast<Eigen::Index>(sens.size());
  auto row_of = [&](const Eigen::MatrixXd& d, Eigen::Index k) {
    return J ? Eigen::RowVectorXd(d.row(k)) : Eigen::RowVectorXd(Eigen::RowVectorXd::Zero(ns));
  };
  if (asked_.grashof_crank) {
    const Eigen::Vector2d e = J ? l.crankRockerExcess(dl, de) : l.crankRockerExcess();
    for (int k = 0; k < 2; ++k) excess.emplace_back(e(k), row_of(de, k)), weight.push_back(1.0);
  }
  if (asked_.grashof_margin) {
    // s + l - p - q + margin * l <= 0
    const Eigen::Vector2d e = J ? l.crankRockerExcess(dl, de) : l.crankRockerExcess();
    const double v[4] = {l.ground, l.crank, l.coupler, l.rocker};
    const int longest = static_cast<int>(std::max_element(v, v + 4) - v);
    excess.emplace_back(e(0) + *asked_.grashof_margin * v[longest],
                        J ? Eigen::RowVectorXd(de.row(0) + *asked_.grashof_margin * dl.row(longest))
                          : Eigen::RowVectorXd::Zero(ns));
    weight.push_back(1.0);
  }
  if (asked_.min_transmission_deg) {
    // |cos mu| <= cos(least) at both extremes of the travel
    Eigen::MatrixXd dc;
    const Eigen::Vector2d c = transmissionCosines(model_, *four_bar_, p, travel_, sens, J ? &dc : nullptr);
    // the penalty's slack at a fit's optimum is about 1e-4 deg: 0.01 deg more keeps the result at the angle asked
    const double bound = std::cos((*asked_.min_transmission_deg + 0.01) * M_PI / 180.0);
    excess.emplace_back(-bound - c(0), J ? Eigen::RowVectorXd(-dc.row(0)) : Eigen::RowVectorXd::Zero(ns));
    excess.emplace_back(c(1) - bound, row_of(dc, 1));
    weight.push_back(100.0 * model_.lengthScale()), weight.push_back(100.0 * model_.lengthScale());
  }
  for (size_t k = 0; k < excess.size(); ++k) {
    const auto at = static_cast<Eigen::Index>(k);
    r[k] = weight[k] * std::max(0.0, excess[k].first);
    if (!J) continue;
    J->row(row + at).setZero();
    if (excess[k].first > 0.0) J->row(row + at).head(ns) = weight[k] * excess[k].second;
  }
}

bool TrajectoryObjective::curve(std::span<const double> x, Eigen::MatrixXd& points) {
  if (const int rows = requirementRows()) {
    double r[8];
    requirements(x, r, nullptr, 0);
    for (int k = 0; k < rows; ++k)
      if (r[k] > 0.0) return false;
  }
  multibody::Simulator& sim = samples_ ? *samples_ : *plain_;
  ++calls_;
  sim.run(design_.full(x), samples_run_);
  if (!samples_run_.summary.ok()) return false;
  points = samples_run_.points.leftCols(2);
  return true;
}

bool TrajectoryObjective::feasible(std::span<const double> x) {
  Eigen::MatrixXd c;
  return curve(x, c);
}

const Placement& TrajectoryObjective::placement(std::span<const double> x) {
  if (!placement_) {
    const size_t np = design_.index.size();
    const std::vector<double> head(x.begin(), x.begin() + static_cast<std::ptrdiff_t>(np));
    placement_ = detectPlacement(model_, design_.index, design_.full(head),
                                 [this](std::span<const double> y, Eigen::MatrixXd& c) { return curve(y, c); }, head);
  }
  return *placement_;
}

std::vector<double> TrajectoryObjective::withInstants(std::span<const double> x) {
  std::vector<double> all(x.begin(), x.begin() + static_cast<std::ptrdiff_t>(design_.index.size()));
  if (!timing_) return std::vector<double>(x.begin(), x.end());
  const FreeTiming& ft = *timing_;
  const multibody::SimulationResult run = samples_->run(design_.full(all));
  std::vector<double> tau(static_cast<size_t>(ft.points));
  if (run.points.rows() < 2) {  // a design that does not move: the points spread evenly over the cycle
    for (int i = 0; i < ft.points; ++i) tau[static_cast<size_t>(i)] = ft.t0 + ft.period * i / ft.points;
  } else {
    // the samples nearest the points in order along the cycle; one before
    // the first point's lies one cycle later
    const PathMatch m = orderedMatch(run.points.leftCols(2), target_.x, target_.y);
    for (size_t i = 0; i < tau.size(); ++i) tau[i] = run.t(m.sample[i]) + (m.wrapped[i] ? ft.period : 0.0);
  }
  const std::vector<double> z = ft.fromInstants(tau);
  all.insert(all.end(), z.begin(), z.end());
  return all;
}

TrajectoryObjective::~TrajectoryObjective() = default;

double TrajectoryObjective::operator()(std::span<const double> x, std::span<double> grad) {
  if (timing_) {
    evaluatePath(x, !grad.empty());
    const auto K = static_cast<double>(timing_->points);
    const double order = err_.tail(1 + requirementRows()).squaredNorm();  // the order and the requirements
    if (!grad.empty()) {
      const Eigen::VectorXd gr = 2.0 / K * (jac_.transpose() * err_);
      std::copy(gr.data(), gr.data() + gr.size(), grad.begin());
    }
    const long missed = timing_->points - reached_ + (complete_ || reached_ < timing_->points ? 0 : 1);
    return (sse_ + order + static_cast<double>(missed) * penalty_) / K;
  }
  ++calls_;
  const std::vector<double> p = design_.full(x);
  simulator(!grad.empty()).run(p, r_);
  const auto K = static_cast<Eigen::Index>(target_.t.size());
  const Eigen::Index skip = skip_;
  const Eigen::Index reached = std::max<Eigen::Index>(0, r_.points.rows() - skip);
  double f = 0;
  if (!grad.empty()) std::fill(grad.begin(), grad.end(), 0.0);
  for (Eigen::Index k = 0; k < std::min(K, reached); ++k) {
    const double ex = r_.points(k + skip, 0) - target_.x[static_cast<size_t>(k)];
    const double ey = r_.points(k + skip, 1) - target_.y[static_cast<size_t>(k)];
    f += ex * ex + ey * ey;
    if (!grad.empty())
      for (size_t j = 0; j < grad.size(); ++j)
        grad[j] += 2 * (ex * r_.dpoints[j](k + skip, 0) + ey * r_.dpoints[j](k + skip, 1));
  }
  complete_ = reached >= K;
  reached_ = static_cast<long>(std::min(K, reached));
  sse_ = f;
  f += static_cast<double>(K - std::min(K, reached)) * penalty_;
  if (const int rows = requirementRows()) {
    req_.resize(rows);
    req_jac_.resize(rows, static_cast<Eigen::Index>(design_.size()));
    requirements(x, req_.data(), grad.empty() ? nullptr : &req_jac_, 0);
    f += req_.squaredNorm();
    for (size_t j = 0; j < grad.size(); ++j) grad[j] += 2 * req_.dot(req_jac_.col(static_cast<Eigen::Index>(j)));
  }
  for (double& g : grad) g /= static_cast<double>(K);
  return f / static_cast<double>(K);
}

bool TrajectoryObjective::residuals(std::span<const double> x, Eigen::VectorXd& res, Eigen::MatrixXd* J) {
  if (timing_) {
    if (!evaluatePath(x, J != nullptr)) return false;
    const double w = 1.0 / std::sqrt(static_cast<double>(timing_->points));
    res = w * err_;
    if (J) *J = w * jac_;
    return true;
  }
  ++calls_;
  simulator(J != nullptr).run(design_.full(x), r_);
  const auto K = static_cast<Eigen::Index>(target_.t.size());
  const Eigen::Index skip = skip_;
  if (r_.points.rows() - skip < K) return false;
  const double w = 1.0 / std::sqrt(static_cast<double>(K));
  const int rows = requirementRows();
  res.resize(2 * K + rows);
  for (Eigen::Index k = 0; k < K; ++k) {
    res(2 * k) = w * (r_.points(k + skip, 0) - target_.x[static_cast<size_t>(k)]);
    res(2 * k + 1) = w * (r_.points(k + skip, 1) - target_.y[static_cast<size_t>(k)]);
  }
  if (J) {
    const auto n = static_cast<Eigen::Index>(design_.index.size());
    J->resize(2 * K + rows, n);
    for (Eigen::Index j = 0; j < n; ++j)
      for (Eigen::Index k = 0; k < K; ++k) {
        (*J)(2 * k, j) = w * r_.dpoints[static_cast<size_t>(j)](k + skip, 0);
        (*J)(2 * k + 1, j) = w * r_.dpoints[static_cast<size_t>(j)](k + skip, 1);
      }
  }
  if (rows) {
    requirements(x, res.data() + 2 * K, J, 2 * K);
    res.tail(rows) *= w;
    if (J) J->bottomRows(rows) *= w;
  }
  return true;
}

Method parseMethod(const std::string& n) {
  if (n == "surrogate") return Method::Surrogate;
  if (n == "local") return Method::Local;
  if (n == "derivative-free") return Method::DerivativeFree;
  if (n == "global") return Method::Global;
  if (n == "hybrid") return Method::Hybrid;
  throw std::invalid_argument("unknown method '" + n + "' (surrogate, local, derivative-free, global, hybrid)");
}

const char* synthesisStopName(SynthesisStop s) {
  switch (s) {
    case SynthesisStop::TargetReached: return "target reached";
    case SynthesisStop::Converged: return "converged";
    case SynthesisStop::NoiseLevel: return "noise level";
    case SynthesisStop::Agreed: return "agreed";
    case SynthesisStop::BudgetUsed: return "budget used";
    case SynthesisStop::NetworkEstimate: return "network estimate";
    case SynthesisStop::Singular: return "singular";
    case SynthesisStop::Failed: return "failed";
  }
  return "?";
}

std::string methodName(Method m) {
  switch (m) {
    case Method::Surrogate: return "surrogate";
    case Method::Local: return "local";
    case Method::DerivativeFree: return "derivative-free";
    case Method::Global: return "global";
    case Method::Hybrid: return "hybrid";
  }
  return "?";
}

namespace {

nlopt::algorithm algorithmByName(const std::string& name) {
  static const std::vector<std::pair<std::string, nlopt::algorithm>> known{
      {"LD_SLSQP", nlopt::LD_SLSQP},     {"LD_LBFGS", nlopt::LD_LBFGS},       {"LD_MMA", nlopt::LD_MMA},
      {"LN_BOBYQA", nlopt::LN_BOBYQA},   {"LN_SBPLX", nlopt::LN_SBPLX},       {"GN_CRS2_LM", nlopt::GN_CRS2_LM},
      {"GN_ISRES", nlopt::GN_ISRES},     {"G_MLSL_LDS", nlopt::G_MLSL_LDS}};
  for (const auto& [n, a] : known)
    if (n == name) return a;
  std::string list = "LM (local methods)";
  for (const auto& k : known) list += ", " + k.first;
  throw std::invalid_argument("unknown NLopt algorithm '" + name + "' (" + list + ")");
}

// How a stage of a method ended: for programs and for people.
struct Stop {
  SynthesisStop reason = SynthesisStop::Failed;
  std::string text;
  bool stationary = false;  ///< ended at a first-order minimum (LM's gradient test)
};

Stop resultOf(nlopt::result r) {
  switch (r) {
    case nlopt::SUCCESS: return {SynthesisStop::Converged, "success"};
    case nlopt::STOPVAL_REACHED: return {SynthesisStop::TargetReached, "target RMSE reached"};
    case nlopt::FTOL_REACHED: return {SynthesisStop::Converged, "objective tolerance reached"};
    case nlopt::XTOL_REACHED: return {SynthesisStop::Converged, "design tolerance reached"};
    case nlopt::MAXEVAL_REACHED: return {SynthesisStop::BudgetUsed, "evaluation budget used"};
    case nlopt::MAXTIME_REACHED: return {SynthesisStop::BudgetUsed, "time budget used"};
    case nlopt::ROUNDOFF_LIMITED: return {SynthesisStop::Converged, "round-off limited"};
    default: return {SynthesisStop::Failed, "failure"};
  }
}

// One NLopt run on the unit box z in [0, 1]^d (x = lower + z (upper - lower)).
void runNlopt(TrajectoryObjective& f, nlopt::algorithm alg, std::vector<double>& x, int evals, double stopRmse,
              Stop& termination, const std::string& localName = "") {
  const DesignSpace& d = f.design();
  const size_t n = d.size();
  std::vector<double> w(n), z(n);
  for (size_t k = 0; k < n; ++k) {
    w[k] = d.upper[k] - d.lower[k];
    z[k] = std::clamp((x[k] - d.lower[k]) / w[k], 0.0, 1.0);
  }
  nlopt::opt opt(alg, static_cast<unsigned>(n));
  opt.set_lower_bounds(std::vector<double>(n, 0.0));
  opt.set_upper_bounds(std::vector<double>(n, 1.0));
  struct Ctx {
    TrajectoryObjective* f;
    const DesignSpace* d;
    const std::vector<double>* w;
  } ctx{&f, &d, &w};
  opt.set_min_objective(
      [](unsigned m, const double* zz, double* g, void* data) -> double {
        auto& c = *static_cast<Ctx*>(data);
        std::vector<double> xx(m), gx(g ? m : 0);
        for (unsigned k = 0; k < m; ++k) xx[k] = c.d->lower[k] + zz[k] * (*c.w)[k];
        const double v = (*c.f)(xx, gx);
        if (g)
          for (unsigned k = 0; k < m; ++k) g[k] = gx[k] * (*c.w)[k];
        return v;
      },
      &ctx);
  opt.set_stopval(stopRmse * stopRmse);
  opt.set_maxeval(evals);
  opt.set_xtol_rel(1e-12);
  opt.set_ftol_rel(1e-15);
  if (alg == nlopt::G_MLSL_LDS) {
    nlopt::opt local(algorithmByName(localName.empty() ? "LD_SLSQP" : localName), static_cast<unsigned>(n));
    local.set_xtol_rel(1e-10);
    local.set_ftol_rel(1e-14);
    local.set_stopval(stopRmse * stopRmse);
    local.set_maxeval(100);
    opt.set_local_optimizer(local);
  }
  if (alg == nlopt::GN_CRS2_LM) opt.set_population(static_cast<unsigned>(10 * (n + 1)));
  double v = 0;
  try {
    termination = resultOf(opt.optimize(z, v));
  } catch (const nlopt::roundoff_limited&) {
    termination = {SynthesisStop::Converged, "round-off limited"};
  } catch (const nlopt::forced_stop&) {
    termination = {SynthesisStop::Failed, "stopped"};
  } catch (const std::runtime_error& e) {
    // NLopt's SLSQP reports its own inner iteration limit as "bug: more than
    // iter SQP iterations"; it is a stop, not a defect.
    const std::string what = e.what();
    termination = what.find("more than iter SQP iterations") != std::string::npos
                      ? Stop{SynthesisStop::BudgetUsed, "SLSQP's inner iteration limit reached"}
                      : Stop{SynthesisStop::Failed, "NLopt stopped with a failure (" + what + ")"};
  }
  for (size_t k = 0; k < n; ++k) x[k] = d.lower[k] + z[k] * w[k];
}

// A least-squares problem on a box: the residuals at x (and their Jacobian
// when asked), false where x is singular.
struct BoxLeastSquares {
  std::vector<double> lower, upper;
  std::function<bool(const std::vector<double>& x, Eigen::VectorXd& r, Eigen::MatrixXd* J)> residuals;
  bool geodesic = false;  ///< bend each step along the valley (a path's valleys are curved)
};

std::string shortNumber(double v) {
  std::ostringstream os;
  os.precision(2);
  os << v;
  return os.str();
}

// First-order optimality on the unit box, scale-free: the largest cosine
// between the residuals and a column of J that is free to move (a variable
// on a bound pushed outward is held there); 0 where r vanishes.
double gradientCosine(const Eigen::MatrixXd& J, const Eigen::VectorXd& r, const Eigen::VectorXd& z) {
  const double rn = r.norm();
  if (rn == 0.0) return 0.0;
  double worst = 0.0;
  for (Eigen::Index k = 0; k < J.cols(); ++k) {
    const double g = J.col(k).dot(r), cn = J.col(k).norm();
    if ((z(k) <= 0.0 && g > 0.0) || (z(k) >= 1.0 && g < 0.0) || cn == 0.0) continue;
    worst = std::max(worst, std::abs(g) / (cn * rn));
  }
  return worst;
}

// Levenberg-Marquardt (Marquardt's diagonal scaling) on the unit box, each
// trial projected onto it: for a least-squares objective with the exact
// Jacobian it needs a handful of simulations where a general method needs
// dozens. A singular trial is rejected like a worse one. Returns the final
// objective, or nothing if the start itself is singular.
std::optional<double> levenbergMarquardt(const BoxLeastSquares& pr, std::vector<double>& x, int evals, double stopRmse,
                                          Stop& termination) {
  const auto n = static_cast<Eigen::Index>(pr.lower.size());
  Eigen::VectorXd w(n), z(n);
  for (Eigen::Index k = 0; k < n; ++k) {
    const auto K = static_cast<size_t>(k);
    w(k) = pr.upper[K] - pr.lower[K];
    z(k) = std::clamp((x[K] - pr.lower[K]) / w(k), 0.0, 1.0);
  }
  auto toX = [&](const Eigen::VectorXd& zz) {
    std::vector<double> xx(static_cast<size_t>(n));
    for (Eigen::Index k = 0; k < n; ++k) xx[static_cast<size_t>(k)] = pr.lower[static_cast<size_t>(k)] + zz(k) * w(k);
    return xx;
  };
  Eigen::VectorXd r, rt;
  Eigen::MatrixXd J, Jt;
  if (!pr.residuals(toX(z), r, &J)) return std::nullopt;
  J = J * w.asDiagonal();
  double cost = r.squaredNorm(), mu = -1;
  int used = 1;
  termination = {SynthesisStop::BudgetUsed, "evaluation budget used"};
  while (used < evals) {
    if (std::sqrt(cost) <= stopRmse) {
      termination = {SynthesisStop::TargetReached, "target RMSE reached"};
      break;
    }
    // A variable on a bound that the descent would push out of the box is
    // held there (its column dropped): a projected step along it does not
    // descend, and would stall the iteration at the bound.
    Eigen::VectorXd g = J.transpose() * r;
    Eigen::MatrixXd Ja = J;
    for (Eigen::Index k = 0; k < n; ++k)
      if ((z(k) <= 0.0 && g(k) > 0.0) || (z(k) >= 1.0 && g(k) < 0.0)) Ja.col(k).setZero(), g(k) = 0.0;
    const Eigen::MatrixXd A = Ja.transpose() * Ja;
    // The damping mu D is relative to A's own diagonal already: Marquardt's
    // 1e-3 of it (a timed hybrid: 8 calls median, 14 at 1e-3 of A's largest
    // entry). A path's curved valleys keep the heavier start, which acts as
    // a trust region there (its hybrid: 2,450 calls median, 2,860 at 1e-3).
    if (mu < 0) mu = pr.geodesic ? 1e-3 * A.diagonal().maxCoeff() : 1e-3;
    const Eigen::VectorXd D = A.diagonal().cwiseMax(1e-12 * A.diagonal().maxCoeff() + 1e-300);
    const auto M = (A + mu * Eigen::MatrixXd(D.asDiagonal())).ldlt();
    Eigen::VectorXd step = M.solve(-g);
    if (pr.geodesic) {
      // Geodesic acceleration (Transtrum and Sethna 2012): the residuals'
      // second derivative along the step, by a finite difference, bends the
      // step along a curved valley; a step it would bend too much is refused.
      const double h = 0.1;
      ++used;
      if (pr.residuals(toX((z + h * step).cwiseMax(0.0).cwiseMin(1.0)), rt, nullptr)) {
        const Eigen::VectorXd a = M.solve(-(Ja.transpose() * ((2.0 / h) * ((rt - r) / h - Ja * step))));
        if (2.0 * a.norm() > 0.75 * step.norm()) {
          mu *= 8;
          if (mu > 1e20) {
            termination = {SynthesisStop::Converged, "no further descent"};
            break;
          }
          continue;
        }
        step += 0.5 * a;
      }
    }
    const Eigen::VectorXd zt = (z + step).cwiseMax(0.0).cwiseMin(1.0);
    if ((zt - z).norm() < 1e-15) {
      termination = {SynthesisStop::Converged, "design tolerance reached"};
      break;
    }
    ++used;
    if (pr.residuals(toX(zt), rt, &Jt) && rt.squaredNorm() < cost) {
      const double drop = cost - rt.squaredNorm();
      z = zt, r = rt, J = Jt * w.asDiagonal(), cost = rt.squaredNorm();
      mu = std::max(mu * 0.2, 1e-20);
      // An inexact target's minimum: the objective stops falling (what is
      // left is the integration's noise) at a point where the residuals are
      // orthogonal to every free column of J. Waiting there for the target
      // RMSE spent 300 more evaluations and then the global search.
      if (drop <= 1e-10 * (cost + drop)) {
        const double cosine = gradientCosine(J, r, z);
        termination = {SynthesisStop::Converged,
                       (cosine <= 1e-5 ? "objective stopped falling at a minimum (gradient cosine "
                                       : "objective stopped falling short of a minimum (gradient cosine ") +
                           shortNumber(cosine) + ")",
                       cosine <= 1e-5};
        break;
      }
    } else {
      mu *= 8;
      if (mu > 1e20) {
        termination = {SynthesisStop::Converged, "no further descent"};
        break;
      }
    }
  }
  if (termination.reason == SynthesisStop::Converged && !termination.stationary)
    termination.stationary = gradientCosine(J, r, z) <= 1e-5;
  x = toX(z);
  return cost;
}

// LM on the objective's residuals (a path's in its instants too, along its curved valleys).
std::optional<double> levenbergMarquardt(TrajectoryObjective& f, std::vector<double>& x, int evals, double stopRmse,
                                          Stop& termination) {
  const BoxLeastSquares pr{f.design().lower, f.design().upper,
                           [&f](const std::vector<double>& y, Eigen::VectorXd& r, Eigen::MatrixXd* J) { return f.residuals(y, r, J); },
                           f.timing() != nullptr};
  return levenbergMarquardt(pr, x, evals, stopRmse, termination);
}

void runLocal(TrajectoryObjective& f, const std::string& name, std::vector<double>& x, int evals, double stopRmse,
              Stop& termination) {
  if (name == "LM") {
    if (const auto cost = levenbergMarquardt(f, x, evals, stopRmse, termination)) {
      // stuck (a valley of singular designs, the box): SLSQP from where LM
      // stopped; not for a path, whose LM runs out of budget in a long valley
      // (SLSQP's 300 more evaluations took none of 575 descents nearer, on 10 cases)
      if (std::sqrt(*cost) > 10 * stopRmse && !f.timing() && !termination.stationary) {
        runNlopt(f, nlopt::LD_SLSQP, x, evals, stopRmse, termination);
        termination.text = "LM stalled, then LD_SLSQP: " + termination.text;
      }
      return;
    }
    // a singular start has no residual Jacobian: let SLSQP find its way out of the penalty first
    runNlopt(f, nlopt::LD_SLSQP, x, evals, stopRmse, termination);
    Stop more;
    if (levenbergMarquardt(f, x, evals, stopRmse, more)) termination = {more.reason, termination.text + ", then LM: " + more.text};
    return;
  }
  runNlopt(f, algorithmByName(name), x, evals, stopRmse, termination);
}

// runLocal, the way down at the coarse tolerance (to o.coarse_rmse), the
// end at the scoring one.
void descend(TrajectoryObjective& f, const std::string& name, std::vector<double>& x, const SolverOptions& o,
             Stop& termination) {
  const long calls0 = f.calls();
  if (o.coarse_rmse > o.stop_rmse) {
    f.useCoarse(true);
    runLocal(f, name, x, o.max_evals, o.coarse_rmse, termination);
    f.useCoarse(false);
  }
  const int left = std::max(10, o.max_evals - static_cast<int>(f.calls() - calls0));
  runLocal(f, name, x, left, o.stop_rmse, termination);
}

// A path's descent options: a descent's valley can be long (a step's
// geodesic probe counts too): a budget of 300 stopped descents that 650
// evaluations finish.
SolverOptions pathDescent(const SolverOptions& o) {
  SolverOptions each = o;
  each.max_evals = 4 * o.max_evals;
  return each;
}

// Design x (the parameters' part) moved by T as the model's placement
// allows (x itself without one), its curve given, with the instants where
// the moved curve passes nearest the points; nothing if placed outside the box.
std::optional<std::vector<double>> placedStart(TrajectoryObjective& f, std::vector<double> x,
                                               const Eigen::MatrixXd& curve, const Similarity& T) {
  const DesignSpace& d = f.design();
  const size_t np = d.index.size();
  const Placement& pl = f.placement(x);
  if (pl.freedom().any()) {
    const CurveOf curveOf = [&f](std::span<const double> y, Eigen::MatrixXd& c) { return f.curve(y, c); };
    const auto y = place(pl, x, curve, T, curveOf, std::span<const double>(d.lower.data(), np),
                         std::span<const double>(d.upper.data(), np));
    if (!y) return std::nullopt;
    x = *y;
  }
  return f.withInstants(x);
}

// The agreement rule on an inexact target (minima.hpp): a round of the
// search may end the search when two descents from different starts, one of
// them blind, end at its best objective and it has as many distinct designs
// as asked for. On 20 noisy paths (fourbar9, 0.5 % of the size) this kept
// the exhaustive search's optimum on 19, at a median 23.6 s against 28.1 s.
bool agreed(const SolverOptions& o, const Minima& seen, Stop& termination) {
  if (o.exhaustive || !seen.bestAgreed() || static_cast<int>(seen.size()) < o.solutions) return false;
  termination = {SynthesisStop::Agreed, termination.text + "; two descents from different starts agree on the best minimum", true};
  return true;
}

// Whether a path's search holds what it was asked for: as many distinct
// designs at the target (within 10x the stopping RMSE) as o.solutions.
bool enoughExact(const SolverOptions& o, const Minima& seen) {
  const double exact = 10 * o.stop_rmse;
  return static_cast<int>(seen.countAtMost(exact * exact)) >= std::max(1, o.solutions);
}

// Draws a design's parameters (the design variables but the instants) into x.
using DrawDesign = std::function<void(std::mt19937_64& rng, std::vector<double>& x)>;

// One round of a path's search: designs drawn by `draw` that meet the
// requirements and complete the cycle (`screened` of them), ranked by how
// well their curve, placed as the model allows, passes through the points
// in order (one simulation each, path_alignment.hpp); then LM from the best
// `descents`, each placed first and its instants where its curve passes
// nearest the points. Keeps the best design in best/bestF; true once one
// converges.
bool screenAndDescend(TrajectoryObjective& f, const SolverOptions& o, const DrawDesign& draw, uint64_t seed,
                      int screened, int descents, const std::string& round, std::vector<double>& best, double& bestF,
                      Stop& termination, Minima& seen, bool blind) {
  const DesignSpace& d = f.design();
  const size_t np = d.index.size();
  const SolverOptions each = pathDescent(o);
  const std::span<const double> lower(d.lower.data(), np), upper(d.upper.data(), np);
  struct Candidate {
    double cost;
    std::vector<double> x;
    Eigen::MatrixXd curve;
    Similarity placement;
  };
  // the screen ranks shapes: 16 of a dense path's points, evenly by order, tell them apart
  std::vector<double> sx, sy;
  const size_t K = f.target().size(), kept = std::min<size_t>(K, 16);
  for (size_t i = 0; i < kept; ++i) {
    const size_t at = kept == K ? i : i * (K - 1) / (kept - 1);
    sx.push_back(f.target().x[at]), sy.push_back(f.target().y[at]);
  }
  std::mt19937_64 rng(seed);
  // the best by cost: four for each descent, as a placed design may leave the box
  const int pool = 4 * descents;
  std::vector<Candidate> top;
  int found = 0;
  Eigen::MatrixXd c;
  std::vector<double> x(np);
  for (long n = 0; found < screened && n < 50L * screened; ++n) {
    draw(rng, x);
    if (!f.curve(x, c)) continue;
    ++found;
    const PathAlignment a = alignPath(c, sx, sy, f.placement(x).freedomAt(x, lower, upper));
    if (static_cast<int>(top.size()) == pool && a.match.cost >= top.back().cost) continue;
    if (static_cast<int>(top.size()) == pool) top.pop_back();
    const auto at = std::upper_bound(top.begin(), top.end(), a.match.cost,
                                     [](double v, const Candidate& e) { return v < e.cost; });
    top.insert(at, Candidate{a.match.cost, x, c, a.placement});
  }
  int tried = 0;
  for (const Candidate& cand : top) {
    if (tried == descents) break;
    const auto placed = placedStart(f, cand.x, cand.curve, cand.placement);
    if (!placed) continue;  // placed outside the box
    std::vector<double> y = *placed;
    Stop how;
    descend(f, "LM", y, each, how);
    ++tried;
    const double v = f(y, {});
    if (best.empty() || v < bestF) best = y, bestF = v;
    seen.add(y, v, how.stationary, blind);
    termination = {how.reason, round + ": LM from screened design " + std::to_string(tried) + " of " +
                                   std::to_string(found) + ", " + how.text, how.stationary};
    if (enoughExact(o, seen)) return true;
  }
  // at the round's end, not at its first agreement: two descents agreeing
  // mid-round had settled in a popular local minimum on 2 of 20 noisy paths
  return agreed(o, seen, termination);
}

// A path's global search: rounds (o.global_restarts + 1, other seeds) of
// screenAndDescend over uniform draws in the box, 40 screened designs per
// descent, until one converges.
std::vector<double> pathSearch(TrajectoryObjective& f, const SolverOptions& o, Stop& termination, Minima& seen) {
  const DesignSpace& d = f.design();
  const size_t np = d.index.size();
  const int descents = o.multistarts > 0 ? o.multistarts : 24;
  const DrawDesign uniform = [&d, np](std::mt19937_64& rng, std::vector<double>& x) {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (size_t i = 0; i < np; ++i) x[i] = d.lower[i] + u(rng) * (d.upper[i] - d.lower[i]);
  };
  std::vector<double> best;
  double bestF = 0;
  termination = {SynthesisStop::Failed, "no design in the box completes the cycle"};
  for (int k = 0; k <= o.global_restarts; ++k)
    if (screenAndDescend(f, o, uniform, o.seed + static_cast<unsigned long>(k) * 7919, 40 * descents, descents,
                         "round " + std::to_string(k + 1), best, bestF, termination, seen, true))
      return best;
  if (best.empty()) best = f.withInstants(d.centre());
  return best;
}

// The global method: its search over the whole box, then the local polish;
// restarted (up to o.global_restarts times) while the result is not
// converged. Even restarts search again with another seed; odd ones run the
// polish from kMultistarts seeded random points of the box instead: a
// population method can settle, seed after seed, in the same wide basin on a
// bound while the answer sits in a narrow one (seen on case 0 of seed 1:
// CRS2 four times at yO2 = 0, RMSE 1.34 mm). 16 starts: that case's basin
// is narrow, and which start finds it moves with the integrator's rounding
// (4 starts took restart 3; 8 took restart 1 until a change of 1e-13 in the
// interpolant made all 16 of restarts 1 and 3 miss; 16 find it at start 10
// of restart 1). Each start costs only where the search did not converge. Starts
// drawn only among designs whose motion completes did worse (99 % instead of
// 100 % on two of three 100-case seeds): LM from a singular start follows the
// penalty out. Returns the best design found.
std::vector<double> globalSearch(TrajectoryObjective& f, const std::string& alg, const SolverOptions& o,
                                 Stop& termination, Minima& seen) {
  if (f.timing()) return pathSearch(f, o, termination, seen);
  const int kMultistarts = o.multistarts > 0 ? o.multistarts : 16;
  std::vector<double> best;
  double bestF = 0;
  auto keep = [&](const std::vector<double>& x, bool stationary) {
    const double v = f(x, {});
    seen.add(x, v, stationary);
    if (best.empty() || v < bestF) best = x, bestF = v;
    return std::sqrt(bestF) <= 10 * o.stop_rmse;
  };
  const DesignSpace& d = f.design();
  for (int k = 0; k <= o.global_restarts; ++k) {
    const unsigned long seed = o.seed + static_cast<unsigned long>(k) * 7919;
    Stop first, second;
    if (k % 2 == 1) {
      std::mt19937_64 rng(seed);
      std::uniform_real_distribution<double> u(0.0, 1.0);
      bool done = false;
      for (int j = 0; j < kMultistarts && !done; ++j) {
        std::vector<double> x(d.index.size());
        for (size_t i = 0; i < x.size(); ++i) x[i] = d.lower[i] + u(rng) * (d.upper[i] - d.lower[i]);
        descend(f, "LM", x, o, second);
        done = keep(x, second.stationary);
        termination = {second.reason, "restart " + std::to_string(k) + ": LM from random start " + std::to_string(j + 1) + ", " + second.text};
      }
      if (done) break;
      continue;
    }
    nlopt::srand(seed);
    std::vector<double> x = d.centre();
    f.useCoarse(o.coarse_rmse > o.stop_rmse);  // exploring: the coarse tolerance
    runNlopt(f, algorithmByName(alg), x, o.global_evals, o.stop_rmse, first);
    f.useCoarse(false);
    descend(f, "LM", x, o, second);
    termination = {second.reason, (k ? "restart " + std::to_string(k) + ": " : std::string()) + first.text + ", then " + second.text};
    if (keep(x, second.stationary)) break;
  }
  return best;
}

// The timing-free surrogate's starts (path_network.hpp): the network's shape
// for each frame of the points, placed where they are (alignPath, place),
// best first by how well the placed curve passes through the points in
// order; each with its instants. Empty if no estimate completes the cycle;
// `complete` counts those that do.
std::vector<std::vector<double>> networkPathStarts(TrajectoryObjective& f, const PathEstimates& est, int& complete) {
  const DesignSpace& d = f.design();
  const size_t np = d.index.size();
  const std::span<const double> lower(d.lower.data(), np), upper(d.upper.data(), np);
  std::vector<std::pair<double, std::vector<double>>> ranked;
  Eigen::MatrixXd c;
  complete = 0;
  for (const std::vector<double>& x : est.designs) {
    if (!f.curve(x, c)) continue;
    ++complete;
    const PathAlignment a = alignPath(c, f.target().x, f.target().y, f.placement(x).freedomAt(x, lower, upper));
    if (auto placed = placedStart(f, x, c, a.placement)) ranked.emplace_back(a.match.cost, std::move(*placed));
  }
  std::stable_sort(ranked.begin(), ranked.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<std::vector<double>> starts;
  for (auto& r : ranked) starts.push_back(std::move(r.second));
  return starts;
}

// The surrogate and hybrid methods on a path, from the estimates of a path
// network, the nearest designs of an index (o.candidates of them), or both.
// The surrogate: the best placed estimate. The hybrid: LM from each placed
// estimate, best placed first; then, while none converges, two rounds of the
// path search's screen over designs drawn around the estimates (a fifth of
// the network's output range, as wide as its validation error and more), 8
// descents from the best of 80 each.
std::vector<double> pathNetworkMethod(TrajectoryObjective& f, Method method, const SolverOptions& o,
                                      const surrogate::SurrogateModel* net, const PathIndex* index, Stop& stop,
                                      Minima& seen, SynthesisResult& r) {
  const DesignSpace& d = f.design();
  const size_t np = d.index.size();
  const std::span<const double> lower(d.lower.data(), np), upper(d.upper.data(), np);
  PathEstimates est;
  if (net) est = pathEstimates(*net, f.model(), d.index, lower, upper, f.target().x, f.target().y);
  if (index) {
    PathEstimates near = nearestPathDesigns(*index, f.model(), d.index, lower, upper, f.target().x, f.target().y,
                                            o.candidates);
    for (auto& v : near.designs) est.designs.push_back(std::move(v));
    if (est.spread.empty()) est.spread = near.spread;
  }
  const std::vector<std::vector<double>> starts = networkPathStarts(f, est, r.candidates_complete);
  r.candidates = static_cast<int>(est.designs.size());
  const std::string source = net && index ? "the network's and the index's" : net ? "the network's" : "the index's";
  stop = {SynthesisStop::NetworkEstimate, starts.empty() ? source + " estimates (none completes the cycle)"
                                                         : source + " best placed estimate"};
  if (method == Method::Surrogate) return starts.empty() ? f.withInstants(est.designs.front()) : starts.front();
  const SolverOptions each = pathDescent(o);
  std::vector<double> best;
  double bestF = 0;
  for (size_t k = 0; k < starts.size(); ++k) {
    std::vector<double> x = starts[k];
    Stop how;
    descend(f, "LM", x, each, how);
    const double v = f(x, {});
    if (best.empty() || v < bestF) best = x, bestF = v;
    seen.add(x, v, how.stationary, false);
    stop = {how.reason, "LM from " + source + " placed estimate " + std::to_string(k + 1) + " of " +
                            std::to_string(starts.size()) + ", " + how.text, how.stationary};
    if (enoughExact(o, seen)) return best;
  }
  long n = 0;
  const DrawDesign around = [&](std::mt19937_64& rng, std::vector<double>& x) {
    const std::vector<double>& e = est.designs[static_cast<size_t>(n++) % est.designs.size()];
    std::normal_distribution<double> g(0.0, 0.2);
    for (size_t i = 0; i < np; ++i) x[i] = std::clamp(e[i] + est.spread[i] * g(rng), d.lower[i], d.upper[i]);
  };
  for (int k = 0; k < 2; ++k)
    if (screenAndDescend(f, o, around, o.seed + static_cast<unsigned long>(k) * 7919, 80, 8,
                         "around " + source + " estimates, round " + std::to_string(k + 1), best, bestF, stop, seen, false))
      break;
  if (best.empty()) best = starts.empty() ? f.withInstants(est.designs.front()) : starts.front();
  return best;
}

// A timed target's residuals against white noise: their mean square over
// half the mean square of successive differences, about 1 for independent
// noise (the ratio's spread over 500 points: about 0.05) and 1 + m^2 / (2
// sigma^2) for a smooth misfit m under noise sigma, so a ratio up to
// kNoiseRatio leaves a misfit below 0.8 sigma. Nothing for targets too sparse
// to tell (a smooth misfit at a few points looks like noise).
constexpr double kNoiseRatio = 1.3;
std::optional<double> noiseRatio(TrajectoryObjective& f, const std::vector<double>& x) {
  const auto K = static_cast<Eigen::Index>(f.target().size());
  if (K < 50) return std::nullopt;
  Eigen::VectorXd r;
  if (!f.residuals(x, r, nullptr) || r.size() < 2 * K) return std::nullopt;
  double sq = 0, diff = 0;
  for (Eigen::Index k = 0; k < K; ++k) {
    sq += r.segment<2>(2 * k).squaredNorm();
    if (k > 0) diff += (r.segment<2>(2 * k) - r.segment<2>(2 * k - 2)).squaredNorm();
  }
  sq /= static_cast<double>(K), diff /= static_cast<double>(K - 1);
  return diff > 0 ? std::optional<double>(sq / (0.5 * diff)) : std::nullopt;
}

}  // namespace

SynthesisResult synthesise(TrajectoryObjective& f, Method method, const SolverOptions& o,
                           const surrogate::SurrogateModel* net, const PathIndex* index, const TrajectoryIndex* nearest) {
  const auto t0 = Clock::now();
  const long calls0 = f.calls();
  SynthesisResult r;
  Stop stop;
  r.method = methodName(method);
  const DesignSpace& d = f.design();
  std::vector<double> x = o.start ? *o.start : d.centre();
  std::vector<std::vector<double>> candidates;  // a trajectory network's, best simulated fit first
  if (x.size() != d.index.size()) throw std::invalid_argument("the start has the wrong number of design variables");
  const bool networked = method == Method::Surrogate || method == Method::Hybrid;
  // the parameters' part of the design tells minima apart (a path's instants follow from it)
  Minima seen(d.lower, d.upper, d.index.size());
  if (index) {
    requireIndexFor(*index, f.model());
    if (!f.timing()) throw std::invalid_argument("a path index serves paths without timing; the target is timed");
  }
  if (nearest && f.timing()) throw std::invalid_argument("a trajectory index serves timed targets; this one is a path");
  if (networked && (net || (!index && !nearest))) {  // an index alone serves its kind of target
    if (!net)
      throw std::invalid_argument("the " + r.method + " method needs a trained network (--network) or a path index; " +
                                  "the global and local methods need neither");
    requireNetworkFor(*net, f.model());
    if (f.timing() && !net->path)
      throw std::invalid_argument("the " + r.method + " method on a path without timing needs a path network "
                                  "(`mechsynth train-paths`); this one reads timed trajectories");
    if (!f.timing() && net->path)
      throw std::invalid_argument("this network reads paths without timing; the target is timed (drop its t column, "
                                  "or use a trajectory network)");
  }
  if (networked && f.timing()) {
    const std::string source = net && index ? "path network + index" : net ? "path network" : "path index";
    r.algorithm = method == Method::Hybrid ? source + " + LM" : source;
    x = pathNetworkMethod(f, method, o, net, index, stop, seen, r);
  } else {
  if (networked) {
    const std::string what = nearest ? "the trajectory index" : "the network";
    const int64_t steps = nearest ? nearest->samples() : net->arch.steps;
    const std::vector<std::string>& names = nearest ? nearest->names() : net->names;
    if (!f.target().dense || static_cast<int64_t>(f.target().t.size()) != steps)
      throw std::invalid_argument(what + " needs the dense trajectory: " + std::to_string(steps) +
                                  " points at the model's sample instants");
    if (names.size() != d.index.size())
      throw std::invalid_argument(what + " holds other parameters than the design variables");
    for (size_t k = 0; k < d.index.size(); ++k)
      if (names[k] != f.model().parameters()[static_cast<size_t>(d.index[k])].name)
        throw std::invalid_argument(what + " holds '" + names[k] + "' where the design has '" +
                                    f.model().parameters()[static_cast<size_t>(d.index[k])].name + "'");
    std::vector<float> traj;
    for (size_t k = 0; k < f.target().t.size(); ++k)
      traj.push_back(static_cast<float>(f.target().x[k])), traj.push_back(static_cast<float>(f.target().y[k]));
    candidates = nearest ? nearest->nearest(traj.data(), o.candidates) : surrogate::predictCandidates(*net, traj.data());
    if (candidates.size() > 1) {
      // several candidates (a mixture's, a CVAE's, the nearest sets'), best simulated fit first (one simulation each)
      std::vector<std::pair<double, size_t>> fit;
      for (size_t k = 0; k < candidates.size(); ++k) {
        fit.emplace_back(f(candidates[k], {}), k);
        r.candidates_complete += f.lastComplete();
      }
      std::stable_sort(fit.begin(), fit.end());
      std::vector<std::vector<double>> ranked;
      for (const auto& [v, k] : fit) ranked.push_back(candidates[k]);
      candidates = std::move(ranked);
      r.candidates = static_cast<int>(candidates.size());
    }
    x = candidates.front();
    stop = {SynthesisStop::NetworkEstimate, nearest ? "the nearest set of best fit"
                                            : candidates.size() > 1 ? "the network's best candidate" : "network estimate"};
    r.algorithm = nearest ? "trajectory index" : "network";
  }
  x = f.withInstants(x);  // a path: the start's instants where it passes nearest the points
  switch (method) {
    case Method::Surrogate: break;
    case Method::Hybrid:
    case Method::Local:
    {
      // the hybrid starts close: Levenberg-Marquardt on the residuals converges in a few simulations
      const std::string alg = !o.algorithm.empty() ? o.algorithm : method == Method::Hybrid ? "LM" : "LD_SLSQP";
      r.algorithm = (method == Method::Hybrid ? (nearest ? "trajectory index + " : "network + ") : "") + alg;
      // the network's estimate is close already: no coarse descent (it only adds calls)
      if (method != Method::Hybrid) {
        descend(f, alg, x, o, stop);
        break;
      }
      runLocal(f, alg, x, o.max_evals, o.stop_rmse, stop);
      // a mixture's next candidates while the best so far is neither exact nor at the noise
      // (judged again only when the best changes: a simulation each time)
      auto atNoise = [&] {
        const auto ratio = stop.stationary ? noiseRatio(f, x) : std::nullopt;
        return ratio && *ratio <= kNoiseRatio;
      };
      double best = f(x, {});
      bool noise = candidates.size() > 1 && std::sqrt(best) > 10 * o.stop_rmse && atNoise();
      for (size_t k = 1; k < candidates.size() && std::sqrt(best) > 10 * o.stop_rmse && !noise; ++k) {
        std::vector<double> y = candidates[k];
        Stop how;
        runLocal(f, alg, y, o.max_evals, o.stop_rmse, how);
        if (const double v = f(y, {}); v < best) {
          best = v, x = y, stop = {how.reason, std::string(nearest ? "LM from the nearest set " : "LM from the network's candidate ") +
                                                   std::to_string(k + 1) + ", " + how.text,
                                   how.stationary};
          noise = atNoise();
        }
      }
      break;
    }
    case Method::DerivativeFree:
      r.algorithm = o.algorithm.empty() ? "LN_BOBYQA" : o.algorithm;
      runNlopt(f, algorithmByName(r.algorithm), x, 4 * o.max_evals, o.stop_rmse, stop);
      break;
    case Method::Global: {
      const std::string g = o.algorithm.empty() ? "GN_CRS2_LM" : o.algorithm;
      r.algorithm = f.timing() ? "screened multistart + LM" : g + " + LM";
      x = globalSearch(f, g, o, stop, seen);
      break;
    }
  }
  }
  r.objective = f(x, {});
  bool complete = f.lastComplete();
  if (method == Method::Hybrid && !f.timing() && std::sqrt(r.objective) > 10 * o.stop_rmse && stop.stationary) {
    // an inexact target: a minimum that explains all but the noise is the optimum
    if (const auto ratio = noiseRatio(f, x); ratio && *ratio <= kNoiseRatio)
      stop = {SynthesisStop::NoiseLevel, stop.text + "; its residuals are noise (mean square " + shortNumber(*ratio) +
                                             " x half that of their successive differences)", true};
  }
  if (method == Method::Hybrid && std::sqrt(r.objective) > 10 * o.stop_rmse && stop.reason != SynthesisStop::NoiseLevel &&
      stop.reason != SynthesisStop::Agreed) {
    // the network's estimate lay in another basin (the inverse is not unique): search globally
    Stop how;
    const std::vector<double> g = globalSearch(f, "GN_CRS2_LM", o, how, seen);
    if (const double fg = f(g, {}); fg < r.objective) x = g, r.objective = fg, complete = f.lastComplete();
    stop = {how.reason, stop.text + "; not converged, then global: " + how.text};
  }
  r.design = x;
  r.parameters = d.full(x);
  f(x, {});  // the last evaluation is the result's: its instants, its errors
  r.sse = f.lastSse();
  if (f.timing()) r.instants = f.lastInstants(), r.order_excess = f.lastOrderExcess();
  r.termination = stop.text;
  r.stop = stop.reason;
  r.singular = !complete;
  r.score = std::sqrt(r.objective);
  r.rmse = r.score;
  r.reached = static_cast<long>(f.target().size());
  if (r.singular) {
    // What the user reads is the error where the design runs, and where it stops, not the penalty score.
    f(x, {});
    r.reached = f.lastReached();
    r.rmse = r.reached > 0 ? std::sqrt(f.lastSse() / static_cast<double>(r.reached)) : std::nan("");
    std::ostringstream why;
    why << f.lastSummary().cause;
    if (f.lastSummary().cause.find("t = ") == std::string::npos) why << " at t = " << f.lastSummary().t_end << " s";
    r.singular_cause = why.str();
    r.stop = SynthesisStop::Singular;
  }
  if (o.solutions > 1) {
    seen.add(x, r.objective, stop.stationary);
    for (const Minima::Entry& e : seen.best(static_cast<size_t>(o.solutions))) {
      Solution s{e.x, d.full(e.x), 0.0, {}, e.descents};
      f(e.x, {});
      s.rmse = f.lastReached() > 0 ? std::sqrt(f.lastSse() / static_cast<double>(f.lastReached())) : std::nan("");
      s.singular = !f.lastComplete();
      if (f.timing()) s.instants = f.lastInstants();
      r.solutions.push_back(std::move(s));
    }
  } else {
    r.solutions.push_back({r.design, r.parameters, r.rmse, r.instants, 1, r.singular});
  }
  r.simulator_calls = f.calls() - calls0;
  r.wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
  return r;
}

}  // namespace mechsynth::synth
