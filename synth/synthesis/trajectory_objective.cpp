#include "mechsynth/synth/synthesis/trajectory_objective.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace mechsynth::synth {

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

TrajectoryObjective::~TrajectoryObjective() = default;

double TrajectoryObjective::operator()(std::span<const double> x, std::span<double> grad, Accuracy a) const {
  return score(x, grad, a, nullptr);
}

Evaluation TrajectoryObjective::evaluate(std::span<const double> x) const {
  Evaluation e;
  e.objective = score(x, {}, Accuracy::Scoring, &e);
  return e;
}

double TrajectoryObjective::score(std::span<const double> x, std::span<double> grad, Accuracy a, Evaluation* e) const {
  if (!timing_) return scoreTimed(x, grad, a, e);
  Evaluation local;
  Evaluation& ev = e ? *e : local;
  evaluatePath(x, !grad.empty(), a, ev);
  const auto K = static_cast<double>(timing_->points);
  const double order = err_.tail(1 + requirementRows()).squaredNorm();  // the order and the requirements
  if (!grad.empty()) {
    const Eigen::VectorXd gr = 2.0 / K * (jac_.transpose() * err_);
    std::copy(gr.data(), gr.data() + gr.size(), grad.begin());
  }
  const long missed = timing_->points - ev.reached + (ev.complete || ev.reached < timing_->points ? 0 : 1);
  return (ev.sse + order + static_cast<double>(missed) * penalty_) / K;
}

double TrajectoryObjective::scoreTimed(std::span<const double> x, std::span<double> grad, Accuracy a,
                                       Evaluation* e) const {
  ++calls_;
  const std::vector<double> p = design_.full(x);
  simulator(!grad.empty(), a).run(p, run_);
  const auto K = static_cast<Eigen::Index>(target_.t.size());
  const Eigen::Index skip = skip_;
  const Eigen::Index reached = std::max<Eigen::Index>(0, run_.points.rows() - skip);
  double f = 0;
  if (!grad.empty()) std::fill(grad.begin(), grad.end(), 0.0);
  for (Eigen::Index k = 0; k < std::min(K, reached); ++k) {
    const double ex = run_.points(k + skip, 0) - target_.x[static_cast<size_t>(k)];
    const double ey = run_.points(k + skip, 1) - target_.y[static_cast<size_t>(k)];
    f += ex * ex + ey * ey;
    if (!grad.empty())
      for (size_t j = 0; j < grad.size(); ++j)
        grad[j] += 2 * (ex * run_.dpoints[j](k + skip, 0) + ey * run_.dpoints[j](k + skip, 1));
  }
  if (e) {
    e->complete = reached >= K;
    e->reached = static_cast<long>(std::min(K, reached));
    e->sse = f;
    e->summary = run_.summary;
  }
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

bool TrajectoryObjective::residuals(std::span<const double> x, Eigen::VectorXd& res, Eigen::MatrixXd* J,
                                    Accuracy a) const {
  if (timing_) {
    Evaluation e;
    if (!evaluatePath(x, J != nullptr, a, e)) return false;
    const double w = 1.0 / std::sqrt(static_cast<double>(timing_->points));
    res = w * err_;
    if (J) *J = w * jac_;
    return true;
  }
  ++calls_;
  simulator(J != nullptr, a).run(design_.full(x), run_);
  const auto K = static_cast<Eigen::Index>(target_.t.size());
  const Eigen::Index skip = skip_;
  if (run_.points.rows() - skip < K) return false;
  const double w = 1.0 / std::sqrt(static_cast<double>(K));
  const int rows = requirementRows();
  res.resize(2 * K + rows);
  for (Eigen::Index k = 0; k < K; ++k) {
    res(2 * k) = w * (run_.points(k + skip, 0) - target_.x[static_cast<size_t>(k)]);
    res(2 * k + 1) = w * (run_.points(k + skip, 1) - target_.y[static_cast<size_t>(k)]);
  }
  if (J) {
    const auto n = static_cast<Eigen::Index>(design_.index.size());
    J->resize(2 * K + rows, n);
    for (Eigen::Index j = 0; j < n; ++j)
      for (Eigen::Index k = 0; k < K; ++k) {
        (*J)(2 * k, j) = w * run_.dpoints[static_cast<size_t>(j)](k + skip, 0);
        (*J)(2 * k + 1, j) = w * run_.dpoints[static_cast<size_t>(j)](k + skip, 1);
      }
  }
  if (rows) {
    requirements(x, res.data() + 2 * K, J, 2 * K);
    res.tail(rows) *= w;
    if (J) J->bottomRows(rows) *= w;
  }
  return true;
}

}  // namespace mechsynth::synth
