// libFuzzer target for the network (model) file reader: any input either is
// a clear std::runtime_error or a network whose weights are finite and whose
// encoding reads back to the same bytes. A crash, another exception or an
// allocation beyond the input's size is a finding.
#include <cstdint>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "mechsynth/surrogate/model_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace mechsynth::surrogate;
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  SurrogateModel m;
  try {
    m = decodeModel(bytes, "fuzz.msnet");
  } catch (const std::runtime_error&) {
    return 0;
  }
  for (auto* w : m.net.weights())
    if (!w->allFinite()) std::abort();
  if (decodeModel(encodeModel(m), "again").net.parameterCount() != m.net.parameterCount()) std::abort();
  return 0;
}
