// Files written atomically: to a temporary name beside the target, flushed
// and synced, then renamed over it. A reader never sees half a file, and a
// failure (a full disk, a kill) leaves the previous file, if any, intact.
//
// What is at the path is never destroyed: a symlink is followed (the link
// stays and its target is replaced), a FIFO, a character device or another
// non-regular file is written through (`--csv /dev/stdout` works, a device
// node is never replaced by a plain file), so is a link through /proc (what
// /dev/stdout is: it names an open file, a pipe or a redirect), and a
// directory is refused.
#pragma once

#include <cstdio>
#include <string>
#include <string_view>

namespace mechsynth::common {

class AtomicFile {
 public:
  /// Throws std::runtime_error naming the path and the system's reason
  /// (std::invalid_argument for a directory).
  explicit AtomicFile(std::string path);
  ~AtomicFile();  ///< removes the temporary file unless committed
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  void write(const void* data, size_t bytes);
  void write(std::string_view s) { write(s.data(), s.size()); }
  /// Replaces bytes already written at `offset` (a header once a count is
  /// known); refused when writing through to a pipe or device.
  void overwrite(long offset, std::string_view s);
  /// Flushes what is written so far and asks the system to start writing it
  /// to disk, without waiting (Linux; elsewhere only the flush): a large
  /// file's commit then finds little left to sync.
  void startWriteback();
  /// Flushes, syncs (unless `sync` is false) and renames onto the target.
  /// Without the sync the file is whole after a kill of the process but may
  /// be torn after a crash of the machine: for files that carry a checksum.
  void commit(bool sync = true);
  /// True when the target is a pipe or device written directly.
  bool writesThrough() const { return through_; }

 private:
  [[noreturn]] void fail(const char* what);
  std::string path_, target_, tmp_;
  std::FILE* f_ = nullptr;
  bool through_ = false;
};

void writeFileAtomically(const std::string& path, std::string_view content, bool sync = true);

/// Removes the temporary files (NAME.tmp.PID.N) that processes no longer
/// running left in `dir` when they were killed; returns how many.
int removeStaleTemporaries(const std::string& dir);

}  // namespace mechsynth::common
