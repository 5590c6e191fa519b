// The paper's evaluation protocol (the paper's section 5) for every method: N
// seeded random non-singular cases inside the parameter ranges, the true
// trajectory of each simulated, every method asked for the parameters, the
// estimate simulated and compared. Cases run in parallel, each with its
// own simulators; the results do not depend on the thread count (only the
// times do). Under MPI the ranks share the cases (rank r takes r, r + N, ...)
// and every rank ends with all of them: the same results as one process.
#pragma once

#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "mechsynth/common/ranks.hpp"
#include "mechsynth/synth/synthesis/synthesis.hpp"

namespace mechsynth::synth {

struct ComparedMethod {
  std::string label;  ///< e.g. "surrogate lambda0.3", "local"
  Method method;
  const surrogate::SurrogateModel* network = nullptr;
  const PathIndex* index = nullptr;  ///< a path's nearest-neighbour inverse (path_index.hpp)
  const TrajectoryIndex* nearest = nullptr;  ///< a timed target's (trajectory_index.hpp)
};

struct CaseResult {
  std::vector<double> truth;            ///< the case's parameters
  Eigen::MatrixXd target;               ///< its trajectory (T x 2), or a path's points
  double size = 0;                      ///< the RMS distance of the target's points from their centroid (before noise)
  std::vector<SynthesisResult> result;  ///< per method, in the order given
  /// A timed case's cognate that keeps the timing, where the model's family
  /// holds it (cognates.hpp): the same trajectory, so a method's parameter
  /// error is the smaller of the two.
  std::optional<std::vector<double>> twin;
  /// An untimed case: per method, the Chamfer distance between the whole
  /// cycles of its design and of the truth (chamferDistance); infinite
  /// where the design does not complete the cycle.
  std::vector<double> chamfer;
  /// An untimed case: per method, the distinct mechanisms among its
  /// solutions at the target (RMSE within 1e-6 of the size, fixed pivots
  /// further apart than 1 % of it; distinct_mechanisms.hpp): found by the
  /// search itself, and with every such solution's cognates added.
  std::vector<double> exact_found, exact_with_cognates;
};

struct MethodStats {
  std::string label;
  double rmse_median = 0, rmse_p90 = 0, rmse_max = 0;
  double under_001 = 0, under_1 = 0, singular = 0;  ///< shares of the cases
  double under_relative = 0;                        ///< share with RMSE <= 1e-6 of the target's size
  double param_error_median = 0;                    ///< median over cases of mean |p - p_true|, the smaller over a timed pair
  double calls_median = 0, ms_median = 0, ms_mean = 0;
  double chamfer_median = std::nan(""), chamfer_p90 = std::nan("");  ///< untimed cases
  double candidates_complete = std::nan("");  ///< a path's network or index: the share of its candidates that complete the cycle
  /// untimed cases: distinct exact mechanisms per case (CaseResult::exact_found), their median and the share
  /// of cases with two or more; the median with cognates
  double exact_found_median = std::nan(""), two_or_more = std::nan(""), with_cognates_median = std::nan("");
};

struct ComparisonOptions {
  int cases = 100;
  uint64_t seed = 1;
  int threads = 2;
  SolverOptions solver;
  bool progress = true;
  /// > 0: untimed cases, paths of that many points at random instants of the
  /// cycle (sorted, seeded), which every method fits with free timing.
  int free_points = 0;
  /// > 0: each target point moved by Gaussian noise of this standard deviation
  /// on x and y [length], or of this share of the target's size when
  /// noise_relative (a measurement: no design reaches it exactly). Seeded
  /// apart from the cases, which stay those without noise.
  double noise = 0;
  bool noise_relative = false;
  /// What every method's design must meet (a four-bar's), imposed in each
  /// search as in `synth --require`.
  DesignRequirements requirements;
  const common::Ranks* ranks = nullptr;  ///< the processes sharing the cases (null: this one alone)
  /// Whether the options make sense (cases and threads positive, 0 or at
  /// least 3 points, noise finite and not negative, a valid search); why not in *why.
  bool isValid(std::string* why) const;
};

std::vector<CaseResult> runComparison(const multibody::Model& model, const std::vector<ComparedMethod>& methods,
                                      const ComparisonOptions& o);
MethodStats summarise(const std::vector<CaseResult>& cases, size_t method, const std::string& label);

/// A case's distinct exact designs by one method (CaseResult::exact_found's):
/// its solutions within 1e-6 of the size, one per set of fixed pivots 1 % of
/// the size apart.
std::vector<std::vector<double>> exactDesigns(const multibody::Model& model, const CaseResult& c, size_t method);

}  // namespace mechsynth::synth
