#include "synth/model_identity.hpp"

#include <cstdio>
#include <sstream>
#include <vector>

#include "common/checksum.hpp"
#include "multibody/linkage_format.hpp"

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
    // degrees and "0.5236 * t" in radians are one law): its values at the
    // samples and half-way between, to 12 digits.
    if (line.rfind("drive ", 0) == 0 && driver < m.drivers().size()) {
      const auto& law = m.drivers()[driver++].law;
      const auto& span = m.span();
      std::string values;
      char buf[32];
      const int n = 2 * span.samples - 1;
      for (int k = 0; k < n; ++k) {
        std::snprintf(buf, sizeof buf, "%.12g,", law.derivative(0, span.t0 + (span.t1 - span.t0) * k / (n - 1)));
        values += buf;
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
  std::istringstream a(trained), b(model);
  std::string la, lb;
  for (int line = 1;; ++line) {
    const bool ha = static_cast<bool>(std::getline(a, la)), hb = static_cast<bool>(std::getline(b, lb));
    if (!ha && !hb) return "the models differ";  // (not reached: the texts differ)
    if (!ha) la = "(nothing)";
    if (!hb) lb = "(nothing)";
    if (la != lb || !ha || !hb)
      return "it was trained for another model: '" + la + "' where this model has '" + lb +
             "' (line " + std::to_string(line) + " of the models as mechsynth writes them)";
  }
}

}  // namespace mechsynth::synth
