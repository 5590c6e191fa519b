// The checksums meta.json carries: XXH3-64 as `xxhsum -H3` prints it
// (published test values), and the same digits when the bytes come in pieces
// of any sizes, as the dataset's join hashes its files while it writes them.
#include <doctest/doctest.h>

#include <cstdint>
#include <random>
#include <string>

#include "mechsynth/common/checksum.hpp"

using mechsynth::common::Xxh3Stream;
using mechsynth::common::xxh3Hex;

TEST_CASE("checksum: XXH3-64 of known inputs, as xxhsum -H3 prints it") {
  CHECK(xxh3Hex("") == "2d06800538d394c2");
  CHECK(xxh3Hex("abc") == "78af5f94892f3950");
  Xxh3Stream empty;
  CHECK(empty.hex() == "2d06800538d394c2");
}

TEST_CASE("checksum: bytes hashed in random pieces give the digits of the whole, for several seeds") {
  for (uint32_t seed : {1u, 2u, 3u, 4u, 5u}) {
    INFO("seed " << seed);
    std::mt19937 rng(seed);
    // past XXH3's 256-byte stripes and its 1 kB blocks, odd lengths
    std::string bytes(std::uniform_int_distribution<size_t>(5000, 300000)(rng), '\0');
    for (char& c : bytes) c = static_cast<char>(rng());
    Xxh3Stream stream;
    for (size_t at = 0; at < bytes.size();) {
      const size_t n = std::min(bytes.size() - at, std::uniform_int_distribution<size_t>(0, 5000)(rng));
      stream.update(bytes.data() + at, n);
      at += n;
    }
    CHECK(stream.hex() == xxh3Hex(bytes));
    bytes[bytes.size() / 2] ^= 1;  // and a flipped bit changes them
    CHECK(stream.hex() != xxh3Hex(bytes));
  }
}
