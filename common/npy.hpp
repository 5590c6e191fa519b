// NumPy .npy files (format 1.0, little-endian, C order): a streaming writer
// whose header is written first (the row count is known), and a reader that
// memory-maps the file so that arrays far larger than memory can be read.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>
#include <vector>

namespace mechsynth::common {

enum class NpyType { Float64, Float32, Int64 };

/// The header of an array of `shape` (shape[0] = rows); its length is a multiple of 64.
/// At least `min_length` bytes long (padded): a header written before the
/// count is known can be replaced in place by the final one.
std::string npyHeader(NpyType type, const std::vector<int64_t>& shape, size_t min_length = 0);

/// A read-only memory map of one .npy file.
class NpyArray {
 public:
  /// Throws std::runtime_error naming the file and the problem (missing,
  /// truncated, not .npy, wrong dtype or order).
  explicit NpyArray(const std::string& path);
  ~NpyArray();
  NpyArray(NpyArray&& other) noexcept;
  NpyArray(const NpyArray&) = delete;
  NpyArray& operator=(const NpyArray&) = delete;

  NpyType type() const { return type_; }
  const std::vector<int64_t>& shape() const { return shape_; }
  int64_t rows() const { return shape_.empty() ? 0 : shape_[0]; }
  int64_t rowSize() const;  ///< elements per row
  /// The whole file, header included.
  std::string_view file() const { return {static_cast<const char*>(map_), length_}; }
  /// The array's bytes: the file after its header (what a dataset's checksum covers).
  std::string_view payload() const { return file().substr(offset_); }
  size_t headerBytes() const { return offset_; }
  template <class T>
  const T* data() const {
    return reinterpret_cast<const T*>(static_cast<const char*>(map_) + offset_);
  }

 private:
  std::string path_;
  void* map_ = nullptr;
  size_t length_ = 0, offset_ = 0;
  NpyType type_ = NpyType::Float64;
  std::vector<int64_t> shape_;
};

}  // namespace mechsynth::common
