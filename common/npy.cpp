#include "mechsynth/common/npy.hpp"
#include "mechsynth/common/errors.hpp"

#include <algorithm>

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstring>
#include <stdexcept>

namespace mechsynth::common {

namespace {
const char* descr(NpyType t) {
  switch (t) {
    case NpyType::Float64: return "<f8";
    case NpyType::Float32: return "<f4";
    case NpyType::Int64: return "<i8";
  }
  return "?";
}
size_t itemSize(NpyType t) { return t == NpyType::Float32 ? 4 : 8; }
}  // namespace

std::string npyHeader(NpyType type, const std::vector<int64_t>& shape, size_t min_length) {
  std::string tuple = "(";
  for (size_t k = 0; k < shape.size(); ++k) {
    tuple += std::to_string(shape[k]);
    if (shape.size() == 1) tuple += ",";
    else if (k + 1 < shape.size()) tuple += ", ";
  }
  tuple += ")";
  std::string dict = std::string("{'descr': '") + descr(type) + "', 'fortran_order': False, 'shape': " + tuple + ", }";
  std::string h = "\x93NUMPY";
  h += '\x01';
  h += '\x00';
  const size_t total = 10 + dict.size() + 1;
  const size_t padded = (std::max(total, min_length) + 63) / 64 * 64;
  dict.append(padded - total, ' ');
  dict += '\n';
  const auto len = static_cast<uint16_t>(dict.size());
  h += static_cast<char>(len & 0xff);
  h += static_cast<char>(len >> 8);
  return h + dict;
}

int64_t NpyArray::rowSize() const {
  int64_t n = 1;
  for (size_t k = 1; k < shape_.size(); ++k) n *= shape_[k];
  return n;
}

NpyArray::NpyArray(const std::string& path) : path_(path) {
  auto fail = [&](const std::string& why) { throw FileError(path + ": " + why); };
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0) fail(std::string("cannot open: ") + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    ::close(fd);
    fail("cannot stat");
  }
  length_ = static_cast<size_t>(st.st_size);
  if (length_ < 10) {
    ::close(fd);
    fail("truncated: not a .npy file");
  }
  map_ = ::mmap(nullptr, length_, PROT_READ, MAP_SHARED, fd, 0);
  ::close(fd);
  if (map_ == MAP_FAILED) {
    map_ = nullptr;
    fail("cannot map");
  }
  const auto* b = static_cast<const unsigned char*>(map_);
  if (std::memcmp(b, "\x93NUMPY", 6) != 0 || b[6] != 1) fail("not a .npy file (format 1.0)");
  const size_t hlen = b[8] | (static_cast<size_t>(b[9]) << 8);
  offset_ = 10 + hlen;
  if (offset_ > length_) fail("truncated header");
  const std::string h(reinterpret_cast<const char*>(b + 10), hlen);
  if (h.find("'fortran_order': False") == std::string::npos) fail("not in C order");
  if (h.find("'<f8'") != std::string::npos) type_ = NpyType::Float64;
  else if (h.find("'<f4'") != std::string::npos) type_ = NpyType::Float32;
  else if (h.find("'<i8'") != std::string::npos) type_ = NpyType::Int64;
  else fail("unsupported dtype");
  const auto open = h.find("'shape': ("), close = h.find(')', open);
  if (open == std::string::npos || close == std::string::npos) fail("no shape");
  std::string dims = h.substr(open + 10, close - open - 10);
  size_t pos = 0;
  while (pos < dims.size()) {
    while (pos < dims.size() && (dims[pos] == ' ' || dims[pos] == ',')) ++pos;
    if (pos >= dims.size()) break;
    size_t used = 0;
    shape_.push_back(std::stoll(dims.substr(pos), &used));
    pos += used;
  }
  size_t n = itemSize(type_);
  for (auto d : shape_) n *= static_cast<size_t>(d);
  if (offset_ + n > length_) fail("truncated: " + std::to_string(length_ - offset_) + " data bytes, expected " + std::to_string(n));
  if (offset_ + n < length_)
    fail(std::to_string(length_ - offset_) + " data bytes where its header's shape says " + std::to_string(n));
}

NpyArray::NpyArray(NpyArray&& o) noexcept
    : path_(std::move(o.path_)), map_(o.map_), length_(o.length_), offset_(o.offset_), type_(o.type_),
      shape_(std::move(o.shape_)) {
  o.map_ = nullptr;
}

NpyArray::~NpyArray() {
  if (map_) ::munmap(map_, length_);
}

}  // namespace mechsynth::common
