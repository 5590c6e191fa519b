// The chunk files of a dataset job: a chunk's valid sets as one binary file,
// written atomically and checksummed, so that a killed job resumes from the
// chunks it finished and recomputes a torn one.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace mechsynth::synth {

/// One finished chunk: the valid sets of positions [first, first + count) of this shard.
struct Chunk {
  int64_t first = 0, count = 0;
  std::vector<int64_t> index;
  std::vector<double> params;
  std::vector<float> traj;
  std::map<std::string, int64_t> causes;
  int64_t valid() const { return static_cast<int64_t>(index.size()); }
};

/// A chunk file read back: its header, and its bytes, in which index[],
/// params[] and traj[] follow one another from payload_at.
struct ChunkFile {
  int64_t first = 0, count = 0, valid = 0;
  std::map<std::string, int64_t> causes;
  std::string bytes;
  size_t payload_at = 0;
};

/// Binary layout: magic, first, count, valid, P, T2, ncauses, {len, name, n}...,
/// index[valid], params[valid*P], traj[valid*T2], a checksum of all that.
std::string encodeChunk(const Chunk& c, int64_t P, int64_t T2);
/// Reads a chunk file; false if it is missing, truncated, foreign or corrupt
/// (then it is simply computed again).
bool decodeChunk(const std::filesystem::path& path, int64_t P, int64_t T2, ChunkFile& c);
/// Chunk k's file in the chunks' folder.
std::filesystem::path chunkPath(const std::filesystem::path& dir, int64_t k);

}  // namespace mechsynth::synth
