#include "mechsynth/synth/dataset/joined_file.hpp"

namespace mechsynth::synth {

JoinedFile::JoinedFile(const std::filesystem::path& path, common::NpyType type, const std::vector<int64_t>& largest)
    : file_(path.string()), type_(type), header_(common::npyHeader(type, largest)) {
  file_.write(header_);
}

void JoinedFile::append(const char* data, size_t bytes) {
  file_.write(data, bytes);
  hash_.update(data, bytes);
  data_ += bytes, unsent_ += bytes;
  if (unsent_ >= (size_t{64} << 20)) file_.startWriteback(), unsent_ = 0;
}

void JoinedFile::commit(const std::vector<int64_t>& shape) {
  file_.overwrite(0, common::npyHeader(type_, shape, header_.size()));
  file_.commit();
}

JoinedChecksum JoinedFile::checksum() const { return {header_.size() + data_, header_.size(), hash_.hex()}; }

}  // namespace mechsynth::synth
