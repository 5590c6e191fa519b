// libFuzzer target for the target-CSV reader: any input either is a
// LinkageError (file:line:col) or gives points that are finite and, for a
// timed target, strictly increasing in time and within the span; an untimed
// one (a path) has no times, at least kFewestPathPoints points and no point
// twice in a row. Anything else is a finding.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "mechsynth/multibody/format/linkage_lexer.hpp"
#include "mechsynth/synth/synthesis/target_csv.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace mechsynth;
  const std::string text(reinterpret_cast<const char*>(data), size);
  const multibody::TimeSpan span{0.0, 1.0, 500};
  synth::TargetPoints tp;
  try {
    tp = synth::parseTarget(text, "fuzz.csv", &span);
  } catch (const multibody::LinkageError&) {
    return 0;
  }
  if (tp.x.empty() || tp.x.size() != tp.y.size()) std::abort();
  if (!tp.timed) {
    if (!tp.t.empty() || tp.x.size() < synth::kFewestPathPoints) std::abort();
    for (size_t k = 0; k < tp.x.size(); ++k) {
      if (!std::isfinite(tp.x[k]) || !std::isfinite(tp.y[k])) std::abort();
      if (k > 0 && tp.x[k] == tp.x[k - 1] && tp.y[k] == tp.y[k - 1]) std::abort();
    }
    return 0;
  }
  if (tp.t.size() != tp.x.size()) std::abort();
  for (size_t k = 0; k < tp.t.size(); ++k) {
    if (!std::isfinite(tp.t[k]) || !std::isfinite(tp.x[k]) || !std::isfinite(tp.y[k])) std::abort();
    if (tp.t[k] < -1e-12 || tp.t[k] > 1.0 + 1e-12 || (k > 0 && !(tp.t[k] > tp.t[k - 1]))) std::abort();
  }
  return 0;
}
