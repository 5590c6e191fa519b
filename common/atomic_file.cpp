#include "mechsynth/common/atomic_file.hpp"
#include "mechsynth/common/errors.hpp"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>

namespace mechsynth::common {

namespace fs = std::filesystem;

namespace {
std::atomic<unsigned> counter{0};
const std::string kTmp = ".tmp.";
}  // namespace

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)), target_(path_) {
  std::error_code ec;
  // A link's final target, which may not exist yet: replace that, keep the
  // link. A link through /proc (/dev/stdout is /proc/self/fd/1, whose target
  // reads "pipe:[...]") names an open file, not a path: write through it.
  fs::path t(path_);
  bool procLink = false;
  for (int hops = 0; hops < 40 && fs::is_symlink(fs::symlink_status(t, ec)); ++hops) {
    const fs::path next = fs::read_symlink(t, ec);
    if (ec) break;
    t = next.is_absolute() ? next : t.parent_path() / next;
    if (t.string().rfind("/proc/", 0) == 0) {
      procLink = true;
      break;
    }
  }
  target_ = procLink ? path_ : t.string();
  const fs::file_status st = fs::status(target_, ec);
  if (fs::is_directory(st))  // the caller's path is at fault, not the system
    throw std::invalid_argument("cannot write '" + path_ + "': it is a directory");
  through_ = procLink || (fs::exists(st) && !fs::is_regular_file(st));
  if (through_) {
    f_ = std::fopen(target_.c_str(), "wb");  // a FIFO blocks here until it has a reader, as a shell redirect does
    if (!f_) fail("write");
    return;
  }
  tmp_ = target_ + kTmp + std::to_string(::getpid()) + "." + std::to_string(counter++);
  f_ = std::fopen(tmp_.c_str(), "wb");
  if (!f_) fail("write");
  std::setvbuf(f_, nullptr, _IOFBF, 1 << 20);
}

AtomicFile::~AtomicFile() {
  if (f_) {
    std::fclose(f_);
    if (!through_) std::remove(tmp_.c_str());
  }
}

void AtomicFile::fail(const char* what) {
  const std::string reason = std::strerror(errno);
  if (f_) std::fclose(f_), f_ = nullptr;
  if (!through_ && !tmp_.empty()) std::remove(tmp_.c_str());
  throw FileError("cannot " + std::string(what) + " '" + path_ + "': " + reason);
}

void AtomicFile::write(const void* data, size_t bytes) {
  if (bytes && std::fwrite(data, 1, bytes, f_) != bytes) fail("write");
}

void AtomicFile::overwrite(long offset, std::string_view s) {
  if (through_) {
    errno = ESPIPE;
    fail("rewrite a header in");
  }
  if (std::fflush(f_) != 0 || std::fseek(f_, offset, SEEK_SET) != 0) fail("write");
  write(s);
  if (std::fseek(f_, 0, SEEK_END) != 0) fail("write");
}

void AtomicFile::startWriteback() {
  if (std::fflush(f_) != 0) fail("write");
#ifdef __linux__
  // a hint: where the system cannot, commit's fsync writes it all as before
  if (!through_) ::sync_file_range(::fileno(f_), 0, 0, SYNC_FILE_RANGE_WRITE);
#endif
}

void AtomicFile::commit(bool sync) {
  if (std::fflush(f_) != 0 || (sync && !through_ && ::fsync(::fileno(f_)) != 0)) fail("write");
  if (std::fclose(f_) != 0) {
    f_ = nullptr;
    fail("write");
  }
  f_ = nullptr;
  if (!through_ && std::rename(tmp_.c_str(), target_.c_str()) != 0) fail("replace");
}

void writeFileAtomically(const std::string& path, std::string_view content, bool sync) {
  AtomicFile f(path);
  f.write(content);
  f.commit(sync);
}

int removeStaleTemporaries(const std::string& dir) {
  std::error_code ec;
  int removed = 0;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    const auto at = name.rfind(kTmp);
    if (at == std::string::npos || !e.is_regular_file(ec)) continue;
    // NAME.tmp.PID.N: only a dead writer's
    const std::string rest = name.substr(at + kTmp.size());
    const auto dot = rest.find('.');
    if (dot == std::string::npos || dot == 0) continue;
    char* end = nullptr;
    const long pid = std::strtol(rest.c_str(), &end, 10);
    if (end != rest.c_str() + dot || pid <= 0) continue;
    if (pid == ::getpid() || ::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;
    if (fs::remove(e.path(), ec)) ++removed;
  }
  return removed;
}

}  // namespace mechsynth::common
