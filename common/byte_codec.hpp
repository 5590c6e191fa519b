// The one byte codec of mechsynth's binary files (network, checkpoint,
// path index, dataset chunks, the ranks' exchanges): plain values, arrays
// and strings in the machine's byte order, and a sealed file's trailer, the
// XXH3-64 of everything before it (checksum.hpp's hash), which the reader
// checks before it reads anything else.
#pragma once

#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>

#include "mechsynth/common/checksum.hpp"
#include "mechsynth/common/errors.hpp"

namespace mechsynth::common {

class ByteWriter {
 public:
  explicit ByteWriter(std::string start = {}) : b_(std::move(start)) {}
  void reserve(size_t bytes) { b_.reserve(bytes); }
  template <class T>
  void value(const T& v) {
    b_.append(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  /// n values from p, no length written (the reader knows it).
  template <class T>
  void values(const T* p, size_t n) {
    b_.append(reinterpret_cast<const char*>(p), n * sizeof(T));
  }
  void string(std::string_view s) {
    value<uint64_t>(s.size());
    b_ += s;
  }
  const std::string& bytes() const { return b_; }
  /// The bytes with their XXH3-64 appended: a sealed file's content.
  std::string sealed() && {
    const uint64_t h = xxh3(b_);
    value(h);
    return std::move(b_);
  }

 private:
  std::string b_;
};

/// Reads what ByteWriter wrote from b[begin, end); a short or inconsistent
/// buffer throws FileError naming `name`.
class ByteReader {
 public:
  ByteReader(std::string_view b, size_t begin, size_t end, std::string name)
      : b_(b), pos_(begin), end_(end), name_(std::move(name)) {}
  template <class T>
  T value() {
    T v;
    need(sizeof(T));
    std::memcpy(&v, b_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  template <class T>
  void values(T* out, size_t n) {
    if (n > (end_ - pos_) / sizeof(T)) fail("truncated");
    std::memcpy(out, b_.data() + pos_, n * sizeof(T));
    pos_ += n * sizeof(T);
  }
  std::string string() {
    const auto n = value<uint64_t>();
    need(n);
    std::string s(b_.substr(pos_, n));
    pos_ += n;
    return s;
  }
  bool atEnd() const { return pos_ == end_; }
  size_t position() const { return pos_; }
  [[noreturn]] void fail(const std::string& why) const { throw FileError(name_ + ": " + why); }

 private:
  void need(size_t n) const {
    if (n > end_ - pos_) fail("truncated");
  }
  std::string_view b_;
  size_t pos_, end_;
  std::string name_;
};

/// FNV-1a 64: the checksum of the files of mechsynth's first formats
/// (networks of format 1, path indexes of format 1), read for them alone.
inline uint64_t legacyFnv1a(std::string_view b) {
  uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : b) h = (h ^ c) * 0x100000001b3ULL;
  return h;
}

/// Whether b ends with the XXH3-64 of the bytes before it (ByteWriter::sealed),
/// or with their FNV-1a for a file of a first format (`legacy`).
inline bool sealIntact(std::string_view b, bool legacy = false) {
  if (b.size() < 8) return false;
  uint64_t sum = 0;
  std::memcpy(&sum, b.data() + b.size() - 8, 8);
  const std::string_view sealed = b.substr(0, b.size() - 8);
  return (legacy ? legacyFnv1a(sealed) : xxh3(sealed)) == sum;
}

}  // namespace mechsynth::common
