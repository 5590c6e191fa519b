// Checksums of files, as `xxhsum -H3` prints them (XXH3, 64 bits, 16 hex
// digits): a user can check a dataset without mechsynth.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

namespace mechsynth::common {

/// XXH3-64 of the bytes: mechsynth's one hash (file checksums, sealed
/// binary files, the identities of models and data).
uint64_t xxh3(std::string_view bytes);

/// XXH3-64 of the bytes, 16 lowercase hex digits.
std::string xxh3Hex(std::string_view bytes);

/// XXH3-64 of bytes given piece by piece (as a file is written), the same
/// digits as xxh3Hex of them all at once.
class Xxh3Stream {
 public:
  Xxh3Stream();
  ~Xxh3Stream();
  Xxh3Stream(const Xxh3Stream&) = delete;
  Xxh3Stream& operator=(const Xxh3Stream&) = delete;
  void update(const void* data, size_t bytes);
  std::string hex() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace mechsynth::common
