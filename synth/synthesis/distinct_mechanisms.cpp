#include "mechsynth/synth/synthesis/distinct_mechanisms.hpp"

#include <stdexcept>

#include "mechsynth/multibody/model/geometry.hpp"
#include "mechsynth/synth/synthesis/cognates.hpp"

namespace mechsynth::synth {

std::vector<Eigen::Vector2d> fixedPivots(const multibody::Model& m, std::span<const double> p) {
  const auto g = multibody::evaluateGeometry<double>(m, p);
  std::vector<Eigen::Vector2d> pivots;
  for (const auto& j : m.joints()) {
    if (j.i != multibody::kGround && j.j != multibody::kGround) continue;
    const auto& s = g.s[static_cast<size_t>(m.attachment(multibody::kGround, j.at))];
    pivots.emplace_back(s.x(), s.y());
  }
  return pivots;
}

namespace {

// every pivot of a within tol of one of b's
bool covered(const std::vector<Eigen::Vector2d>& a, const std::vector<Eigen::Vector2d>& b, double tol) {
  for (const auto& u : a) {
    bool near = false;
    for (const auto& v : b) near = near || (u - v).norm() <= tol;
    if (!near) return false;
  }
  return true;
}

}  // namespace

bool samePivots(const std::vector<Eigen::Vector2d>& a, const std::vector<Eigen::Vector2d>& b, double tol) {
  return a.size() == b.size() && covered(a, b, tol) && covered(b, a, tol);
}

std::vector<size_t> distinctPivotSets(const std::vector<std::vector<Eigen::Vector2d>>& sets, double tol) {
  std::vector<size_t> kept;
  for (size_t i = 0; i < sets.size(); ++i) {
    bool seen = false;
    for (size_t k : kept) seen = seen || samePivots(sets[i], sets[k], tol);
    if (!seen) kept.push_back(i);
  }
  return kept;
}

std::vector<std::vector<double>> distinctDesigns(const multibody::Model& m, const std::vector<std::vector<double>>& parameters,
                                                 double tol) {
  std::vector<std::vector<Eigen::Vector2d>> sets;
  for (const auto& p : parameters) sets.push_back(fixedPivots(m, p));
  std::vector<std::vector<double>> kept;
  for (size_t k : distinctPivotSets(sets, tol)) kept.push_back(parameters[k]);
  return kept;
}

ExactSolutions countExactSolutions(const multibody::Model& m, const std::vector<std::vector<double>>& parameters,
                                   double tol) {
  std::vector<std::vector<Eigen::Vector2d>> sets;
  for (const auto& p : parameters) sets.push_back(fixedPivots(m, p));
  ExactSolutions n;
  n.found = static_cast<int>(distinctPivotSets(sets, tol).size());  // the designs' own sets first, then their cognates'
  for (const auto& p : parameters) {
    try {
      for (const Cognate& c : fourBarCognates(m, p)) sets.push_back(fixedPivots(c.model, p));
    } catch (const std::invalid_argument&) {
      // no cognates: not a four-bar, or one degenerate at p
    }
  }
  n.with_cognates = static_cast<int>(distinctPivotSets(sets, tol).size());
  return n;
}

}  // namespace mechsynth::synth
