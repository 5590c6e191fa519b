#include "apps/parameter_values.hpp"

#include <cmath>

#include "apps/commands.hpp"
#include "mechsynth/multibody/format/linkage_format.hpp"

namespace mechsynth::apps {

double parseNumber(const std::string& text, const std::string& what) {
  double v = 0.0;
  size_t used = 0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || text.empty() || !std::isfinite(v))
    throw ExitError(2, what + ": '" + text + "' is not a number");
  return v;
}

int parameterIndex(const multibody::Model& m, const std::string& name, const std::string& what) {
  const auto k = m.findParameter(name);
  if (k) return static_cast<int>(k->u());
  const std::string near = multibody::nearestName(name, m.parameterNames());
  throw ExitError(2, what + ": the model has no parameter '" + name + "'" +
                         (near.empty() ? "" : "; did you mean '" + near + "'?"));
}

// Applies NAME=VALUE overrides to the nominal parameters; bad input exits 2.
std::vector<double> parameterValues(const multibody::Model& m, const std::vector<std::string>& sets) {
  std::vector<double> p = m.nominal();
  for (const auto& s : sets) {
    const auto eq = s.find('=');
    if (eq == std::string::npos) throw ExitError(2, "--set " + s + ": expected NAME=VALUE");
    const std::string name = s.substr(0, eq), text = s.substr(eq + 1);
    const auto k = static_cast<size_t>(parameterIndex(m, name, "--set " + s));
    const double v = parseNumber(text, "--set " + s);
    const auto& q = m.parameters()[k];
    if (v < q.lower || v > q.upper)
      throw ExitError(2, "--set " + s + ": outside the range [" + std::to_string(q.lower) + ", " +
                             std::to_string(q.upper) + "] of '" + name + "'");
    p[k] = v;
  }
  return p;
}

}  // namespace mechsynth::apps
