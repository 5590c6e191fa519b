// Little helpers for the binary files (model, checkpoint): a checksum and
// a writer/reader of plain values, arrays and strings.
#pragma once

#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>

#include "mechsynth/surrogate/layer.hpp"
#include "mechsynth/common/errors.hpp"

namespace mechsynth::surrogate {

inline uint64_t fnv1a(const char* p, size_t n) {
  uint64_t h = 0xcbf29ce484222325ULL;
  for (size_t k = 0; k < n; ++k) h = (h ^ static_cast<unsigned char>(p[k])) * 0x100000001b3ULL;
  return h;
}

class ByteWriter {
 public:
  template <class T>
  void value(const T& v) {
    b_.append(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  void string(const std::string& s) {
    value<uint64_t>(s.size());
    b_ += s;
  }
  void array(const Seq<float>& a) {
    value<int64_t>(a.rows()), value<int64_t>(a.cols());
    b_.append(reinterpret_cast<const char*>(a.data()), static_cast<size_t>(a.size()) * sizeof(float));
  }
  const std::string& bytes() const { return b_; }

 private:
  std::string b_;
};

/// Reads what ByteWriter wrote; a short or inconsistent buffer throws with `name`.
class ByteReader {
 public:
  ByteReader(const std::string& b, size_t begin, size_t end, std::string name)
      : b_(b), pos_(begin), end_(end), name_(std::move(name)) {}
  template <class T>
  T value() {
    T v;
    need(sizeof(T));
    std::memcpy(&v, b_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  std::string string() {
    const auto n = value<uint64_t>();
    need(n);
    std::string s = b_.substr(pos_, n);
    pos_ += n;
    return s;
  }
  Seq<float> array() {
    const auto r = value<int64_t>(), c = value<int64_t>();
    if (r < 0 || c < 0 || r > (1 << 24) || c > (1 << 24)) throw common::FileError(name_ + ": corrupt array shape");
    Seq<float> a(r, c);
    need(static_cast<size_t>(r * c) * sizeof(float));
    std::memcpy(a.data(), b_.data() + pos_, static_cast<size_t>(r * c) * sizeof(float));
    pos_ += static_cast<size_t>(r * c) * sizeof(float);
    return a;
  }
  bool atEnd() const { return pos_ == end_; }
  size_t position() const { return pos_; }

 private:
  void need(size_t n) const {
    if (n > end_ - pos_) throw common::FileError(name_ + ": truncated");
  }
  const std::string& b_;
  size_t pos_, end_;
  std::string name_;
};

}  // namespace mechsynth::surrogate
