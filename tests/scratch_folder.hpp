// A test process's scratch folder: /tmp/<prefix>_<pid>, made on first use and
// removed with all it holds when the process ends, so that test runs leave
// nothing behind (they once left gigabytes). MECHSYNTH_KEEP_SCRATCH=1 keeps
// them, to look at a failed case's files.
#pragma once

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>
#include <system_error>

namespace mechsynth::testing {

class ScratchFolder {
 public:
  explicit ScratchFolder(const std::string& prefix)
      : path_(std::filesystem::temp_directory_path() / (prefix + "_" + std::to_string(::getpid()))) {
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ScratchFolder(const ScratchFolder&) = delete;
  ScratchFolder& operator=(const ScratchFolder&) = delete;
  ~ScratchFolder() {
    const char* keep = std::getenv("MECHSYNTH_KEEP_SCRATCH");
    std::error_code ec;  // best effort: a destructor at exit must not throw
    // only by the process that made it (not a forked child that exits)
    if (::getpid() == owner_ && !(keep && std::string(keep) == "1")) std::filesystem::remove_all(path_, ec);
  }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  pid_t owner_ = ::getpid();
};

/// The folder of this prefix for the whole process (one per prefix).
inline const std::filesystem::path& scratchFolder(const std::string& prefix) {
  static std::map<std::string, ScratchFolder> folders;
  auto it = folders.find(prefix);
  if (it == folders.end()) it = folders.try_emplace(prefix, prefix).first;
  return it->second.path();
}

}  // namespace mechsynth::testing
