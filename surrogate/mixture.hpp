// A mixture density head (Bishop 1994): where one trajectory or path has
// several answers (cognates, branches, a family of equal fits), a
// regression averages them into a wrong one; a mixture keeps each. The
// network's last layer gives, per sample, K logits, K x D means and K x D
// log standard deviations of a Gaussian mixture over the D normalised
// parameters u = (p - lower) / (upper - lower); training minimises the
// negative log-likelihood of the true u, and the K means, most probable
// first, are the network's candidates.
#pragma once

#include <vector>

namespace mechsynth::surrogate {

struct Mixture {
  int components = 0;  ///< K (0: a plain regression)
  int parameters = 0;  ///< D
  int outputs() const { return components * (1 + 2 * parameters); }
};

/// The log standard deviations are held in [kLeastLogSigma, kMostLogSigma]
/// (no gradient beyond): a component cannot collapse onto one sample.
inline constexpr double kLeastLogSigma = -7.0, kMostLogSigma = 1.0;

/// -log p(u) under the mixture that the raw outputs `out` (Mixture::outputs
/// of them) describe, and its gradient in those outputs into `grad`.
double mixtureLoss(const Mixture& m, const float* out, const double* u, double* grad);

struct MixtureComponent {
  double weight = 0;          ///< its share of the mixture
  std::vector<double> mean;   ///< normalised parameters
  std::vector<double> sigma;  ///< normalised standard deviations
};
/// The components, most probable first.
std::vector<MixtureComponent> mixtureComponents(const Mixture& m, const float* out);

}  // namespace mechsynth::surrogate
