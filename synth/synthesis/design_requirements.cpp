// A designer's requirements on a four-bar (Grashof crank, margin, least
// transmission angle) as residuals that vanish where they hold.
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "mechsynth/synth/synthesis/trajectory_objective.hpp"

namespace mechsynth::synth {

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
    // (s + l - p - q) / l + margin <= 0, weighted as the transmission angle's
    // cosine: at weight 1 on the length itself a fit's optimum pressed against
    // it kept 0.098 of 0.1 asked; 1e-4 more keeps the result at the margin asked
    const Eigen::Vector2d e = J ? l.crankRockerExcess(dl, de) : l.crankRockerExcess();
    const double v[4] = {l.ground, l.crank, l.coupler, l.rocker};
    const int longest = static_cast<int>(std::max_element(v, v + 4) - v);
    const double L = v[longest], F = *asked_.grashof_margin + 1e-4;
    excess.emplace_back(e(0) / L + F, J ? Eigen::RowVectorXd((de.row(0) - (e(0) / L) * dl.row(longest)) / L)
                                        : Eigen::RowVectorXd::Zero(ns));
    weight.push_back(100.0 * model_.lengthScale());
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

}  // namespace mechsynth::synth
