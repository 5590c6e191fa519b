// The objective on a path without timing: its instants are design variables
// after the parameters (free_timing.hpp), so the errors' Jacobian has the
// output point's velocity in their columns.
#include <algorithm>
#include <cmath>

#include "mechsynth/multibody/model/geometry.hpp"
#include "mechsynth/synth/synthesis/path_alignment.hpp"
#include "mechsynth/synth/synthesis/trajectory_objective.hpp"

namespace mechsynth::synth {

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

bool TrajectoryObjective::evaluatePath(std::span<const double> x, bool derivatives, Accuracy a, Evaluation& e) const {
  ++calls_;
  const size_t np = design_.index.size();
  const FreeTiming& ft = *timing_;
  const auto K = static_cast<Eigen::Index>(ft.points);
  const std::vector<double> tau = ft.instants(x.subspan(np));
  std::vector<double>& wrapped = e.instants;
  wrapped.resize(tau.size());
  for (size_t i = 0; i < tau.size(); ++i) wrapped[i] = ft.wrap(tau[i]);
  // The output instants: t0, the points' instants in time order (coinciding ones shared), the cycle's end.
  std::vector<size_t> order(tau.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](size_t i, size_t j) { return wrapped[i] < wrapped[j]; });
  const double t1 = ft.t0 + ft.period, close = 1e-12 * ft.period;
  std::vector<double> times{ft.t0};
  std::vector<Eigen::Index> row(tau.size());
  for (size_t i : order) {
    const double w = std::min(wrapped[i], t1);
    if (w - times.back() > close) times.push_back(w);
    row[i] = static_cast<Eigen::Index>(times.size()) - 1;
  }
  if (t1 - times.back() > close) times.push_back(t1);
  else times.back() = t1;
  multibody::Simulator& sim = simulator(derivatives, a);
  sim.setOutputTimes(times);
  const std::vector<double> p = design_.full(x);
  sim.run(p, run_);
  const auto g = multibody::evaluateGeometry<double>(model_, std::span<const double>(p));
  const Eigen::Index reached = run_.points.rows();
  const Eigen::Index n = static_cast<Eigen::Index>(design_.size());
  const int rows = requirementRows();
  err_.setZero(2 * K + 1 + rows);
  if (derivatives) jac_.setZero(2 * K + 1 + rows, n);
  if (rows) requirements(x, err_.data() + 2 * K + 1, derivatives ? &jac_ : nullptr, 2 * K + 1);
  e.reached = 0;
  e.sse = 0;
  const double L = model_.lengthScale();
  for (Eigen::Index i = 0; i < K; ++i) {
    const Eigen::Index k = row[static_cast<size_t>(i)];
    if (k >= reached) continue;
    ++e.reached;
    err_(2 * i) = run_.points(k, 0) - target_.x[static_cast<size_t>(i)];
    err_(2 * i + 1) = run_.points(k, 1) - target_.y[static_cast<size_t>(i)];
    e.sse += err_.segment<2>(2 * i).squaredNorm();
    if (!derivatives) continue;
    for (size_t j = 0; j < np; ++j)
      jac_(2 * i, static_cast<Eigen::Index>(j)) = run_.dpoints[j](k, 0),
      jac_(2 * i + 1, static_cast<Eigen::Index>(j)) = run_.dpoints[j](k, 1);
    // dE/dtau: the point's velocity, v_b + omega perp(A s)
    const Eigen::Index c = 3 * out_body_;
    const double phi = run_.q(k, c + 2), w = run_.v(k, c + 2);
    const auto& sa = g.s[static_cast<size_t>(out_att_)];
    const double ax = std::cos(phi) * sa.x() - std::sin(phi) * sa.y();
    const double ay = std::sin(phi) * sa.x() + std::cos(phi) * sa.y();
    const double vx = run_.v(k, c) - w * ay;
    const double vy = run_.v(k, c + 1) + w * ax;
    for (Eigen::Index m = 0; m <= i; ++m)  // tau_i = tau_1 + g_1 + ... + g_i
      jac_(2 * i, static_cast<Eigen::Index>(np) + m) = vx, jac_(2 * i + 1, static_cast<Eigen::Index>(np) + m) = vy;
  }
  // the order: every point within one cycle
  e.order_excess = ft.orderExcess(x.subspan(np));
  err_(2 * K) = L * e.order_excess / ft.period;
  if (derivatives && e.order_excess > 0.0)
    for (Eigen::Index m = 1; m < K; ++m) jac_(2 * K, static_cast<Eigen::Index>(np) + m) = L / ft.period;
  // The instants wrap around the cycle: a design that cannot complete it
  // (stops at a dead centre after the last point) repeats no motion.
  e.summary = run_.summary;
  e.complete = e.reached == K && run_.summary.ok();
  return e.complete;
}

bool TrajectoryObjective::curve(std::span<const double> x, Eigen::MatrixXd& points) const {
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

bool TrajectoryObjective::feasible(std::span<const double> x) const {
  Eigen::MatrixXd c;
  return curve(x, c);
}

const Placement& TrajectoryObjective::placement(std::span<const double> x) const {
  if (!placement_) {
    const size_t np = design_.index.size();
    const std::vector<double> head(x.begin(), x.begin() + static_cast<std::ptrdiff_t>(np));
    placement_ = detectPlacement(model_, design_.index, design_.full(head),
                                 [this](std::span<const double> y, Eigen::MatrixXd& c) { return curve(y, c); }, head);
  }
  return *placement_;
}

std::vector<double> TrajectoryObjective::withInstants(std::span<const double> x) const {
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

}  // namespace mechsynth::synth
