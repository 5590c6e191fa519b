#include "mechsynth/synth/synthesis/levenberg_marquardt.hpp"

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>

namespace mechsynth::synth {

namespace {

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

// The unit box's scaling: x = lower + z w.
struct UnitBox {
  const std::vector<double>& lower;
  Eigen::VectorXd w;
  UnitBox(const BoxLeastSquares& pr) : lower(pr.lower), w(static_cast<Eigen::Index>(pr.lower.size())) {
    for (Eigen::Index k = 0; k < w.size(); ++k) w(k) = pr.upper[static_cast<size_t>(k)] - lower[static_cast<size_t>(k)];
  }
  Eigen::VectorXd toZ(const std::vector<double>& x) const {
    Eigen::VectorXd z(w.size());
    for (Eigen::Index k = 0; k < w.size(); ++k)
      z(k) = std::clamp((x[static_cast<size_t>(k)] - lower[static_cast<size_t>(k)]) / w(k), 0.0, 1.0);
    return z;
  }
  std::vector<double> toX(const Eigen::VectorXd& z) const {
    std::vector<double> x(static_cast<size_t>(w.size()));
    for (Eigen::Index k = 0; k < w.size(); ++k) x[static_cast<size_t>(k)] = lower[static_cast<size_t>(k)] + z(k) * w(k);
    return x;
  }
};

// A variable on a bound that the descent would push out of the box is held
// there (its column of Ja dropped, its gradient g zeroed): a projected step
// along it does not descend, and would stall the iteration at the bound.
void holdAtBounds(const Eigen::MatrixXd& J, const Eigen::VectorXd& r, const Eigen::VectorXd& z, Eigen::MatrixXd& Ja,
                  Eigen::VectorXd& g) {
  g = J.transpose() * r;
  Ja = J;
  for (Eigen::Index k = 0; k < J.cols(); ++k)
    if ((z(k) <= 0.0 && g(k) > 0.0) || (z(k) >= 1.0 && g(k) < 0.0)) Ja.col(k).setZero(), g(k) = 0.0;
}

// Geodesic acceleration (Transtrum and Sethna 2012): the residuals' second
// derivative along the step, by a finite difference (one evaluation), bends
// the step along a curved valley; false for a step it would bend too much.
bool bendAlongValley(const BoxLeastSquares& pr, const UnitBox& box, const Eigen::VectorXd& z, const Eigen::VectorXd& r,
                     const Eigen::MatrixXd& Ja, const Eigen::LDLT<Eigen::MatrixXd>& M, Eigen::VectorXd& step) {
  const double h = 0.1;
  Eigen::VectorXd rt;
  if (!pr.residuals(box.toX((z + h * step).cwiseMax(0.0).cwiseMin(1.0)), rt, nullptr)) return true;
  const Eigen::VectorXd a = M.solve(-(Ja.transpose() * ((2.0 / h) * ((rt - r) / h - Ja * step))));
  if (2.0 * a.norm() > 0.75 * step.norm()) return false;
  step += 0.5 * a;
  return true;
}

// An inexact target's minimum: the objective stops falling (what is left is
// the integration's noise) at a point where the residuals are orthogonal to
// every free column of J. Waiting there for the target RMSE spent 300 more
// evaluations and then the global search.
StageStop stoppedFalling(const Eigen::MatrixXd& J, const Eigen::VectorXd& r, const Eigen::VectorXd& z) {
  const double cosine = gradientCosine(J, r, z);
  return {SynthesisStop::Converged,
          (cosine <= 1e-5 ? "objective stopped falling at a minimum (gradient cosine "
                          : "objective stopped falling short of a minimum (gradient cosine ") +
              shortNumber(cosine) + ")",
          cosine <= 1e-5};
}

}  // namespace

// Levenberg-Marquardt (Marquardt's diagonal scaling) on the unit box, each
// trial projected onto it: for a least-squares objective with the exact
// Jacobian it needs a handful of simulations where a general method needs
// dozens. A singular trial is rejected like a worse one. Returns the final
// objective, or nothing if the start itself is singular.
std::optional<double> levenbergMarquardt(const BoxLeastSquares& pr, std::vector<double>& x, int evals, double stopRmse,
                                          StageStop& termination) {
  const UnitBox box(pr);
  Eigen::VectorXd z = box.toZ(x), r, rt, g;
  Eigen::MatrixXd J, Jt, Ja;
  if (!pr.residuals(box.toX(z), r, &J)) return std::nullopt;
  J = J * box.w.asDiagonal();
  double cost = r.squaredNorm(), mu = -1;
  int used = 1;
  termination = {SynthesisStop::BudgetUsed, "evaluation budget used"};
  // a refused or worse step: heavier damping, until there is no descent left
  auto heavier = [&] {
    mu *= 8;
    if (mu <= 1e20) return false;
    termination = {SynthesisStop::Converged, "no further descent"};
    return true;
  };
  while (used < evals) {
    if (std::sqrt(cost) <= stopRmse) {
      termination = {SynthesisStop::TargetReached, "target RMSE reached"};
      break;
    }
    holdAtBounds(J, r, z, Ja, g);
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
      ++used;
      if (!bendAlongValley(pr, box, z, r, Ja, M, step)) {
        if (heavier()) break;
        continue;
      }
    }
    const Eigen::VectorXd zt = (z + step).cwiseMax(0.0).cwiseMin(1.0);
    if ((zt - z).norm() < 1e-15) {
      termination = {SynthesisStop::Converged, "design tolerance reached"};
      break;
    }
    ++used;
    if (!(pr.residuals(box.toX(zt), rt, &Jt) && rt.squaredNorm() < cost)) {
      if (heavier()) break;
      continue;
    }
    const double drop = cost - rt.squaredNorm();
    z = zt, r = rt, J = Jt * box.w.asDiagonal(), cost = rt.squaredNorm();
    mu = std::max(mu * 0.2, 1e-20);
    if (drop <= 1e-10 * (cost + drop)) {
      termination = stoppedFalling(J, r, z);
      break;
    }
  }
  if (termination.reason == SynthesisStop::Converged && !termination.stationary)
    termination.stationary = gradientCosine(J, r, z) <= 1e-5;
  x = box.toX(z);
  return cost;
}

}  // namespace mechsynth::synth
