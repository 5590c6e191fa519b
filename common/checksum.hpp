// Checksums of whole files, as `xxhsum -H3 FILE` prints them (XXH3, 64
// bits, 16 hex digits): a user can check a dataset without mechsynth.
#pragma once

#include <string>
#include <string_view>

namespace mechsynth::common {

/// XXH3-64 of the bytes, 16 lowercase hex digits.
std::string xxh3Hex(std::string_view bytes);

}  // namespace mechsynth::common
