#include "mechsynth/multibody/integrator/singularity_monitor.hpp"

#include <sstream>
#include <vector>

#include <Eigen/SparseCore>
#include <sunlinsol/sunlinsol_klu.h>
#include <sunmatrix/sunmatrix_sparse.h>

#include "mechsynth/multibody/dae/fold.hpp"
#include "mechsynth/multibody/integrator/condition_estimate.hpp"
#include "mechsynth/multibody/integrator/dense_linear_solver.hpp"

namespace mechsynth::multibody {

namespace {

constexpr const char* kSingular = "singular configuration (dead centre or lost assembly): Phi_q loses rank";

// sign det(A) from KLU's factors L U = P R A Q (L unit, R positive): the
// permutations' parities times the signs of U's diagonal.
int determinantSign(const sun_klu_symbolic& s, const sun_klu_numeric& nm) {
  const auto n = static_cast<size_t>(nm.n);
  auto parity = [n](const auto* perm) {
    std::vector<char> seen(n, 0);
    size_t cycles = 0;
    for (size_t i = 0; i < n; ++i) {
      if (seen[i]) continue;
      ++cycles;
      for (size_t j = i; !seen[j]; j = static_cast<size_t>(perm[j])) seen[j] = 1;
    }
    return (n - cycles) % 2 == 0 ? 1 : -1;
  };
  int sign = parity(nm.Pnum) * parity(s.Q);
  const auto* u = static_cast<const double*>(nm.Udiag);
  for (size_t i = 0; i < n; ++i) {
    if (u[i] == 0.0) return 0;
    if (u[i] < 0.0) sign = -sign;
  }
  return sign;
}

}  // namespace

std::string SingularityMonitor::singularCause(double measure) {
  std::ostringstream os;
  os << kSingular << " (measure " << measure << " of its value at the start)";
  return os.str();
}

DofReport SingularityMonitor::startRank(const Geometry& geo) const {
  if (!sparseKinematic()) return analyseDof(eq_.constraints(), geo.value);
  Frames<double> f;
  eq_.constraints().frames(geo.value.q0.data(), f);
  std::vector<Eigen::Triplet<double, std::int64_t>> entries;
  eq_.constraints().forEachPhiq(geo.value, geo.value.q0.data(), f, [&](int r, int c, double v) { entries.emplace_back(r, c, v); });
  Eigen::SparseMatrix<double, Eigen::ColMajor, std::int64_t> J(eq_.constraints().nc(), eq_.constraints().nq());
  J.setFromTriplets(entries.begin(), entries.end());
  J.makeCompressed();
  if (J.rows() == J.cols() &&
      reciprocalCondition(J.rows(), J.outerIndexPtr(), J.innerIndexPtr(), J.valuePtr()) > kWellConditionedStart) {
    DofReport ok;
    ok.nq = ok.nc = ok.rank = static_cast<int>(J.rows());
    return ok;
  }
  return analyseDof(eq_.constraints(), geo.value);
}

void SingularityMonitor::start(const Geometry& geo, double t0, double t1, const double* y0) {
  geo_ = &geo;
  t0_ = t0, t1_ = t1;
  measure0_ = sparseKinematic() ? 1.0 : rawMeasure(t0, y0);
  rcond0_ = 0.0;  // the first step's sets it
  det_sign_ = 0, crossing_.clear();
  next_fold_try_ = opt_.fold_trigger;
  prev_t_ = t0;
  prev_measure_ = 1.0;
}

double SingularityMonitor::afresh(double t, const double* y, SUNLinearSolver LS, SUNMatrix A) {
  return sparseKinematic() ? stepMeasure(t, LS, A) : rawMeasure(t, y) / measure0_;
}

double SingularityMonitor::stepMeasure(double t, SUNLinearSolver LS, SUNMatrix A) {
  auto* symbolic = SUNLinSol_KLUGetSymbolic(LS);
  auto* numeric = SUNLinSol_KLUGetNumeric(LS);
  auto* common = SUNLinSol_KLUGetCommon(LS);
  if (!symbolic || !numeric) return 1.0;  // no factorisation yet
  double r = 0.0;
  if (sun_klu_condest(SUNSparseMatrix_IndexPointers(A), SUNSparseMatrix_Data(A), symbolic, numeric, common) &&
      common->condest > 0.0)
    r = 1.0 / common->condest;
  if (rcond0_ == 0.0) rcond0_ = r > 0.0 ? r : 1.0;
  const int sign = determinantSign(*symbolic, *numeric);
  if (det_sign_ != 0 && sign != 0 && sign != det_sign_) {
    std::ostringstream os;
    os << kSingular << " between t = " << det_sign_t_ << " and " << t << " s (det Phi_q changes sign)";
    crossing_ = os.str();
    return 0.0;
  }
  det_sign_ = sign, det_sign_t_ = t;
  return r / rcond0_;
}

double SingularityMonitor::rawMeasure(double t, const double* y) {
  if (eq_.analysis() == Analysis::Kinematic) return eq_.singularityMeasure(data_, t, y);
  ConstraintConditioning c = constraintConditioning(eq_.constraints(), geo_->value, y, kNearlyDependent);
  smallest_ = c.smallest;
  weak_ = std::move(c.weak);
  return c.measure;
}

// The fold must lie about where the measure's square, which falls linearly
// in time towards it, would reach zero (up to 3x as far): a fold elsewhere
// (another branch, or a near miss that passes it) is not the one this motion meets.
bool SingularityMonitor::foldAhead(double t, const StepHistory& history, SimulationSummary& sum) {
  const double m = sum.singularity_measure, tp = prev_t_, mp = prev_measure_;
  prev_t_ = t;
  prev_measure_ = m;
  if (eq_.analysis() != Analysis::Kinematic || sparse_ || !(m < next_fold_try_) || !(m < mp) || !(t > tp)) return false;
  next_fold_try_ = m / 4;
  const double span = t1_ - t0_;
  const double t_lin = t + m * m * (t - tp) / (mp * mp - m * m);
  Eigen::VectorXd q(eq_.nq());
  eq_.fullCoordinates(data_, history.newestTime(), history.newest(), q.data());
  const FoldPoint f = locateFold(eq_.constraints(), geo_->value, q.data(), t, 3 * (t_lin - t) + 1e-9 * span);
  if (!f.found || f.t < t - 1e-12 * span || f.t > t1_) return false;
  sum.reason = StopReason::SingularConfiguration;
  sum.t_end = f.t;
  std::ostringstream os;
  os << kSingular << " at t = " << f.t << " s (located by Newton's method on Phi = 0, det Phi_q = 0 from measure " << m
     << " at t = " << t << " s)";
  sum.cause = os.str();
  return true;
}

}  // namespace mechsynth::multibody
