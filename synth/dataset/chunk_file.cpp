#include "mechsynth/synth/dataset/chunk_file.hpp"

#include <cstdio>
#include <cstring>
#include <fstream>

#include "mechsynth/surrogate/bytes.hpp"

namespace mechsynth::synth {

namespace fs = std::filesystem;

namespace {

using surrogate::fnv1a;

constexpr char kChunkMagic[8] = {'M', 'S', 'C', 'H', 'U', 'N', 'K', '2'};

// The chunks' checksum, against torn or damaged files (not an adversary):
// 64-bit words in four independent lanes, some 10x faster than byte-wise
// FNV-1a (the grid's chunks hold 16 GB).
uint64_t checksum(const char* data, size_t n) {
  constexpr uint64_t kMul = 0x9E3779B97F4A7C15ull;
  uint64_t lane[4] = {0x243F6A8885A308D3ull, 0x13198A2E03707344ull, 0xA4093822299F31D0ull, 0x082EFA98EC4E6C89ull};
  size_t i = 0;
  for (; i + 32 <= n; i += 32)
    for (int k = 0; k < 4; ++k) {
      uint64_t w;
      std::memcpy(&w, data + i + 8 * k, 8);
      lane[k] = (lane[k] ^ w) * kMul;
      lane[k] ^= lane[k] >> 29;
    }
  uint64_t h = fnv1a(data + i, n - i) ^ n;
  for (uint64_t l : lane) h = (h ^ l) * kMul, h ^= h >> 31;
  return h;
}

}  // namespace

std::string encodeChunk(const Chunk& c, int64_t P, int64_t T2) {
  std::string b(kChunkMagic, 8);
  size_t bytes = 8 + 6 * 8 + 8 + c.index.size() * 8 + c.params.size() * 8 + c.traj.size() * 4;
  for (const auto& [name, n] : c.causes) bytes += 16 + name.size();
  b.reserve(bytes);  // one copy of the payload, not the doublings of a growing string
  auto put = [&](int64_t v) { b.append(reinterpret_cast<const char*>(&v), 8); };
  put(c.first), put(c.count), put(c.valid()), put(P), put(T2), put(static_cast<int64_t>(c.causes.size()));
  for (const auto& [name, n] : c.causes) {
    put(static_cast<int64_t>(name.size()));
    b += name;
    put(n);
  }
  b.append(reinterpret_cast<const char*>(c.index.data()), c.index.size() * 8);
  b.append(reinterpret_cast<const char*>(c.params.data()), c.params.size() * 8);
  b.append(reinterpret_cast<const char*>(c.traj.data()), c.traj.size() * 4);
  const uint64_t h = checksum(b.data(), b.size());
  b.append(reinterpret_cast<const char*>(&h), 8);
  return b;
}

bool decodeChunk(const fs::path& path, int64_t P, int64_t T2, ChunkFile& c) {
  std::error_code ec;
  const auto size = fs::file_size(path, ec);
  std::ifstream in(path, std::ios::binary);
  if (ec || !in) return false;
  std::string b(static_cast<size_t>(size), '\0');
  if (!in.read(b.data(), static_cast<std::streamsize>(size))) return false;
  if (b.size() < 8 + 6 * 8 + 8 || std::memcmp(b.data(), kChunkMagic, 8) != 0) return false;
  uint64_t h = 0;
  std::memcpy(&h, b.data() + b.size() - 8, 8);
  if (checksum(b.data(), b.size() - 8) != h) return false;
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
