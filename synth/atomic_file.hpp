// Files written atomically: to a temporary name beside the target, flushed
// and synced, then renamed over it. A reader never sees half a file, and a
// failure (a full disk, a kill) leaves the previous file, if any, intact.
#pragma once

#include <cstdio>
#include <string>
#include <string_view>

namespace mechsynth::synth {

class AtomicFile {
 public:
  /// Throws std::runtime_error naming the path and the system's reason.
  explicit AtomicFile(std::string path);
  ~AtomicFile();  ///< removes the temporary file unless committed
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  void write(const void* data, size_t bytes);
  void write(std::string_view s) { write(s.data(), s.size()); }
  /// Replaces bytes already written at `offset` (a header once a count is known).
  void overwrite(long offset, std::string_view s);
  /// Flushes, syncs (unless `sync` is false) and renames onto the target.
  /// Without the sync the file is whole after a kill of the process but may
  /// be torn after a crash of the machine: for files that carry a checksum.
  void commit(bool sync = true);

 private:
  [[noreturn]] void fail(const char* what);
  std::string path_, tmp_;
  std::FILE* f_ = nullptr;
};

void writeFileAtomically(const std::string& path, std::string_view content, bool sync = true);

}  // namespace mechsynth::synth
