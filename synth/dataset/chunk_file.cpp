#include "mechsynth/synth/dataset/chunk_file.hpp"

#include <cstdio>
#include <cstring>
#include <fstream>

#include "mechsynth/common/byte_codec.hpp"

namespace mechsynth::synth {

namespace fs = std::filesystem;

namespace {

// Format 3: sealed by the codec's XXH3-64 (format 2's own checksum is not
// read: such a chunk, left by an earlier mechsynth, is made again).
constexpr char kChunkMagic[8] = {'M', 'S', 'C', 'H', 'U', 'N', 'K', '3'};

}  // namespace

std::string encodeChunk(const Chunk& c, int64_t P, int64_t T2) {
  common::ByteWriter w(std::string(kChunkMagic, 8));
  size_t bytes = 8 + 6 * 8 + 8 + c.index.size() * 8 + c.params.size() * 8 + c.traj.size() * 4;
  for (const auto& [name, n] : c.causes) bytes += 16 + name.size();
  w.reserve(bytes);  // one copy of the payload, not the doublings of a growing string
  for (int64_t v : {c.first, c.count, c.valid(), P, T2, static_cast<int64_t>(c.causes.size())}) w.value(v);
  for (const auto& [name, n] : c.causes) {
    w.value(static_cast<int64_t>(name.size()));
    w.values(name.data(), name.size());
    w.value(n);
  }
  w.values(c.index.data(), c.index.size());
  w.values(c.params.data(), c.params.size());
  w.values(c.traj.data(), c.traj.size());
  return std::move(w).sealed();
}

bool decodeChunk(const fs::path& path, int64_t P, int64_t T2, ChunkFile& c) {
  std::error_code ec;
  const auto size = fs::file_size(path, ec);
  std::ifstream in(path, std::ios::binary);
  if (ec || !in) return false;
  std::string b(static_cast<size_t>(size), '\0');
  if (!in.read(b.data(), static_cast<std::streamsize>(size))) return false;
  if (b.size() < 8 + 6 * 8 + 8 || std::memcmp(b.data(), kChunkMagic, 8) != 0) return false;
  if (!common::sealIntact(b)) return false;
  size_t pos = 8;
  auto get = [&](int64_t& v) {
    if (pos + 8 > b.size() - 8) return false;
    std::memcpy(&v, b.data() + pos, 8);
    pos += 8;
    return true;
  };
  int64_t p = 0, t2 = 0, ncauses = 0;
  if (!get(c.first) || !get(c.count) || !get(c.valid) || !get(p) || !get(t2) || !get(ncauses)) return false;
  if (p != P || t2 != T2 || c.valid < 0 || c.valid > c.count || ncauses < 0 || ncauses > 64) return false;
  c.causes.clear();
  for (int64_t k = 0; k < ncauses; ++k) {
    int64_t len = 0, n = 0;
    if (!get(len) || len < 0 || pos + static_cast<size_t>(len) > b.size()) return false;
    std::string name = b.substr(pos, static_cast<size_t>(len));
    pos += static_cast<size_t>(len);
    if (!get(n)) return false;
    c.causes[name] = n;
  }
  const size_t need = static_cast<size_t>(c.valid) * (8 + 8 * static_cast<size_t>(P) + 4 * static_cast<size_t>(T2));
  if (pos + need + 8 != b.size()) return false;
  c.payload_at = pos;
  c.bytes = std::move(b);
  return true;
}

fs::path chunkPath(const fs::path& dir, int64_t k) {
  char name[32];
  std::snprintf(name, sizeof name, "chunk_%08lld.bin", static_cast<long long>(k));
  return dir / name;
}

}  // namespace mechsynth::synth
