#include "synth/atomic_file.hpp"

#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace mechsynth::synth {

namespace {
std::atomic<unsigned> counter{0};
}

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)) {
  tmp_ = path_ + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
  f_ = std::fopen(tmp_.c_str(), "wb");
  if (!f_) fail("write");
  std::setvbuf(f_, nullptr, _IOFBF, 1 << 20);
}

AtomicFile::~AtomicFile() {
  if (f_) {
    std::fclose(f_);
    std::remove(tmp_.c_str());
  }
}

void AtomicFile::fail(const char* what) {
  const std::string reason = std::strerror(errno);
  if (f_) std::fclose(f_), f_ = nullptr;
  std::remove(tmp_.c_str());
  throw std::runtime_error("cannot " + std::string(what) + " '" + path_ + "': " + reason);
}

void AtomicFile::write(const void* data, size_t bytes) {
  if (bytes && std::fwrite(data, 1, bytes, f_) != bytes) fail("write");
}

void AtomicFile::overwrite(long offset, std::string_view s) {
  if (std::fflush(f_) != 0 || std::fseek(f_, offset, SEEK_SET) != 0) fail("write");
  write(s);
  if (std::fseek(f_, 0, SEEK_END) != 0) fail("write");
}

void AtomicFile::commit(bool sync) {
  if (std::fflush(f_) != 0 || (sync && ::fsync(::fileno(f_)) != 0)) fail("write");
  if (std::fclose(f_) != 0) {
    f_ = nullptr;
    fail("write");
  }
  f_ = nullptr;
  if (std::rename(tmp_.c_str(), path_.c_str()) != 0) fail("replace");
}

void writeFileAtomically(const std::string& path, std::string_view content, bool sync) {
  AtomicFile f(path);
  f.write(content);
  f.commit(sync);
}

}  // namespace mechsynth::synth
