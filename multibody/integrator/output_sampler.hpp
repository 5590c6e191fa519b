// The output sampler of a run: records the result at the output instants
// that each integrator step passes, from the step's interpolant (Newton's
// form over the last step ends, step_history.hpp) and, for sensitivities,
// the cubic Hermite interpolant of s and s' at the step's two ends; the
// output points and their derivatives, the body coordinates and rates, the
// multipliers. On the common path (kinematic analysis, output points of
// integrated bodies only) all the samples of a step are done in one batch.
// Plain Eigen: the simulator hands it what IDAS holds.
#pragma once

#include <array>
#include <utility>
#include <vector>

#include "mechsynth/multibody/dae/equations.hpp"
#include "mechsynth/multibody/integrator/rotation_near.hpp"
#include "mechsynth/multibody/integrator/simulator.hpp"
#include "mechsynth/multibody/integrator/step_history.hpp"

namespace mechsynth::multibody {

class OutputSampler {
 public:
  /// n: the integrated unknowns; sens: the sensitivity parameters; times: the output instants.
  OutputSampler(const Model& model, const Equations& eq, EquationsData& data, const SimulatorOptions& opt,
                const std::vector<int>& sens, const std::vector<double>& times);

  /// Kinematic analysis without recording the bodies: only points are recorded.
  bool outputsOnly() const { return outputs_only_; }
  /// Output point columns: 2 per output.
  Eigen::Index pointColumns() const { return 2 * static_cast<Eigen::Index>(output_attachment_.size()); }

  /// A run starts at t0 with the geometry geo and sensitivities s0, s0' (ns).
  void start(const Geometry& geo, double t0, const std::vector<Eigen::VectorXd>& s0,
             const std::vector<Eigen::VectorXd>& sp0);
  /// s and s' at the step's end tn as the staggered corrector left them:
  /// s_n, and s'_n = s'_pred + cj (s_n - s_pred), the BDF formula IDAS's
  /// final update applies (its own s' vectors may be scratch by now).
  void sensitivityEnd(double tn, const double* const* s_n, const double* const* s_pred,
                      const double* const* sp_pred, double cj);
  /// The step to tn of order `order` passed output instants: load its interpolants.
  void loadStep(double tn, int order, const StepHistory& history);

  /// Stores output row `row` from y (n), y' (kinematic) and the sensitivities (ns x n).
  void record(SimulationResult& r, Eigen::Index row, double t, const double* yv, const double* qdot,
              const std::vector<const double*>& sv);
  /// Records the output instants [row, ...] up to the step's end tret; returns the next row.
  Eigen::Index recordStep(SimulationResult& r, Eigen::Index row, double tret);

 private:
  void evalInterpolant(double t);
  void evalSensitivities(double t);
  void recordBatch(SimulationResult& r, Eigen::Index first, int m, double tret);

  const Equations& eq_;
  EquationsData& data_;
  const SimulatorOptions& opt_;
  const std::vector<int>& sens_;
  const std::vector<double>& times_;
  const Geometry* geo_ = nullptr;
  std::vector<std::pair<int, int>> output_attachment_;  // (moving body or -1, attachment)
  std::vector<int> output_row_;   // offset of each output body's coordinates in y, -1 if prescribed
  std::vector<RotationNear> output_rotation_;  // each output body's rotation, near the last sample's
  bool outputs_only_ = false;     // kinematic analysis without recording the bodies
  bool samples_in_full_ = false;  // the samples need the prescribed bodies too
  bool batch_outputs_ = false;
  Eigen::VectorXd q_full_, qdot_full_;
  std::vector<Eigen::VectorXd> s_full_;
  std::vector<const double*> s_full_ptr_, s_ptr_;

  // The interpolant over the last step in Newton's form about its end tn,
  // loaded once per step instead of evaluated through IDAS per output instant.
  Eigen::MatrixXd Dn_;              // (n x order+1) Newton coefficients d_j
  StepHistory::Nodes interp_z_{};   // its nodes t_{n-j} - tn
  int interp_order_ = 0;
  double interp_tn_ = 0.0;
  std::vector<int> interp_rows_;    // components of y interpolated (all, unless bodies are not recorded)
  Eigen::VectorXd ys_, yds_;        // y and y' at an output instant

  // Sensitivities between step ends: the cubic Hermite interpolant of s and
  // s' at both ends (no IDAS interpolation at all, the cost that dominated
  // with 6 parameters; the steps IDAS picks for its order-k error test keep
  // the interpolation error far below it).
  Eigen::MatrixXd S0_, Sd0_, S1_, Sd1_;  // (n x ns) s and s' at the previous and last step end
  double ts0_ = 0.0, ts1_ = 0.0;
  std::vector<int> sens_rows_;      // components of s that outputs need
  std::vector<int> sens_slot_;      // row of y -> its place in sens_rows (-1: not interpolated)
  std::vector<double> sens_poly_;   // (ns x sens_rows x 4): s = ((c3 u + c2) u + c1) u + c0, u = (t - ts0) / h
  std::vector<Eigen::VectorXd> ss_;  // sensitivities at an output instant

  std::vector<double> b_dt_, b_u_, b_c_, b_s_, b_ax_, b_ay_;  // (samples) scratch of a batch
  std::array<std::vector<double>, 3> b_y_;                    // x, y, phi of a body at the samples
};

// once per step: inline
inline Eigen::Index OutputSampler::recordStep(SimulationResult& r, Eigen::Index row, double tret) {
  const auto nt = static_cast<Eigen::Index>(times_.size());
  if (batch_outputs_) {
    const Eigen::Index first = row;
    while (row < nt && times_[static_cast<size_t>(row)] <= tret * (1 + 1e-15)) ++row;
    recordBatch(r, first, static_cast<int>(row - first), tret);
  }
  while (row < nt && times_[static_cast<size_t>(row)] <= tret * (1 + 1e-15)) {
    const double t = times_[static_cast<size_t>(row)];
    evalInterpolant(std::min(t, tret));
    if (!sens_.empty()) evalSensitivities(std::min(t, tret));
    record(r, row++, t, ys_.data(), yds_.data(), s_ptr_);
  }
  return row;
}

}  // namespace mechsynth::multibody
