#include "mechsynth/synth/synthesis/design_space.hpp"

namespace mechsynth::synth {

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

}  // namespace mechsynth::synth
