#include "mechsynth/synth/synthesis/model_identity.hpp"

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "mechsynth/common/checksum.hpp"
#include "mechsynth/multibody/format/linkage_format.hpp"

namespace mechsynth::synth {

std::string modelIdentity(const multibody::Model& m) {
  std::vector<double> lower;
  for (const auto& p : m.parameters()) lower.push_back(p.lower);
  std::istringstream in(multibody::writeLinkage(m, lower));
  std::string out;
  size_t driver = 0;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    if (line.rfind("param ", 0) == 0)
      if (const auto at = line.find(" step "); at != std::string::npos) line.resize(at);
    // A drive law by what it does, not how it is written ("30 * t" in
    // degrees and "0.5236 * t" in radians are one law): its values at 1001
    // instants of the span, to 12 digits.
    if (line.rfind("drive ", 0) == 0 && driver < m.drivers().size()) {
      const auto& law = m.drivers()[driver++].law;
      const auto& span = m.span();
      std::string values;
      char buf[32];
      const int n = 1001;  // fixed: a change of samples is the simulate line's, not the law's
      for (int k = 0; k < n; ++k) {
        // to_chars with a precision prints as printf's %.12g does, some 5x
        // faster: every use of a network computes this identity
        const double v = law.derivative(0, span.t0 + (span.t1 - span.t0) * k / (n - 1));
        values.append(buf, std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, 12).ptr);
        values += ',';
      }
      std::snprintf(buf, sizeof buf, "%.6g rad", law.derivative(0, span.t1));
      line = line.substr(0, line.find(" = ") + 3) + "a law ending at " + buf + " (values " +
             common::xxh3Hex(values) + ")";
    }
    out += line + '\n';
  }
  return out;
}

std::string identityMismatch(const std::string& trained, const std::string& model) {
  if (trained == model) return "";
  auto lines = [](const std::string& text) {
    std::vector<std::string> out;
    std::istringstream in(text);
    for (std::string l; std::getline(in, l);) out.push_back(l);
    return out;
  };
  const std::vector<std::string> a = lines(trained), b = lines(model);
  // A drive law's fingerprint changes with the span too: name any other
  // difference first, the drive only when it is the one.
  for (const bool drives : {false, true})
    for (size_t k = 0; k < std::max(a.size(), b.size()); ++k) {
      const std::string la = k < a.size() ? a[k] : "(nothing)", lb = k < b.size() ? b[k] : "(nothing)";
      if (la == lb || (!drives && (la.rfind("drive ", 0) == 0 || lb.rfind("drive ", 0) == 0))) continue;
      return "it was trained for another model: '" + la + "' where this model has '" + lb + "' (line " +
             std::to_string(k + 1) + " of the models as mechsynth writes them)";
    }
  return "the models differ";
}

void requireNetworkFor(const surrogate::SurrogateModel& net, const multibody::Model& model) {
  if (net.model_identity.empty())
    throw std::invalid_argument("the network file records no model (written before mechsynth recorded it): "
                                "it cannot be checked against this model; train it again");
  if (const std::string why = identityMismatch(net.model_identity, modelIdentity(model)); !why.empty())
    throw std::invalid_argument("the network does not fit this model: " + why);
}

}  // namespace mechsynth::synth
