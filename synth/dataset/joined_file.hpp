// One of a dataset's final .npy files as the join writes it: a header sized
// for the largest count (the final one replaces it at the end), then the
// rows, hashed as they go (meta.json's checksum of the data, without reading
// the file back) and sent to disk every 64 MB (so the commit's sync finds
// them there): neither is left to the job's serial tail.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "mechsynth/common/atomic_file.hpp"
#include "mechsynth/common/checksum.hpp"
#include "mechsynth/common/npy.hpp"

namespace mechsynth::synth {

/// How meta.json describes a joined file: `tail -c +(header_bytes + 1) FILE |
/// xxhsum -H3` prints data_xxh3.
struct JoinedChecksum {
  uint64_t bytes = 0, header_bytes = 0;
  std::string data_xxh3;
};

class JoinedFile {
 public:
  JoinedFile(const std::filesystem::path& path, common::NpyType type, const std::vector<int64_t>& largest);
  void append(const char* data, size_t bytes);
  /// The header of the final shape (no longer than the first), then the file into place.
  void commit(const std::vector<int64_t>& shape);
  JoinedChecksum checksum() const;

 private:
  common::AtomicFile file_;
  common::NpyType type_;
  std::string header_;
  common::Xxh3Stream hash_;
  size_t data_ = 0, unsent_ = 0;
};

}  // namespace mechsynth::synth
