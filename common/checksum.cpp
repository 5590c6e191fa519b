#include "common/checksum.hpp"

#include <cstdio>

#include <xxhash.h>

namespace mechsynth::common {

std::string xxh3Hex(std::string_view bytes) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(XXH3_64bits(bytes.data(), bytes.size())));
  return buf;
}

}  // namespace mechsynth::common
