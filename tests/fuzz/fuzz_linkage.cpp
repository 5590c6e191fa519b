// libFuzzer target for the linkage parser: any input either is a
// LinkageError or parses, and then its written text reads back to the same
// text. Anything else (another exception, a crash, a hang, unbounded
// memory, written text that does not read back) is a finding.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>

#include "mechsynth/multibody/format/linkage_format.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace mechsynth::multibody;
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::optional<Model> m;
  try {
    m = parseLinkage(text, "fuzz");
  } catch (const LinkageError&) {
    return 0;
  }
  const std::string written = writeLinkage(*m);
  try {
    const Model back = parseLinkage(written, "written");
    if (writeLinkage(back) == written) return 0;
    std::fprintf(stderr, "written text is not a fixed point:\n%s\n", written.c_str());
  } catch (const LinkageError& e) {
    std::fprintf(stderr, "written text does not read back: %s\n%s\n", e.what(), written.c_str());
  }
  std::abort();
}
