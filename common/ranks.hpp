// The processes a job is shared among: MPI ranks when mechsynth runs under
// mpirun (apps/mpi_ranks.cpp implements this on MPI), a lone process
// otherwise (rank 0 of 1). The libraries see only this interface, so they
// and what links them need no MPI.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace mechsynth::common {

class Ranks {
 public:
  virtual ~Ranks() = default;
  virtual int rank() const { return 0; }
  virtual int size() const { return 1; }
  bool root() const { return rank() == 0; }
  /// Whether `mine` holds on every rank; a collective (every rank calls it,
  /// in the same order), so it is also a barrier.
  virtual bool all(bool mine) const { return mine; }
  /// Every rank's `bytes` bytes at `mine`, in rank order, into `all`
  /// (size() x bytes); a collective.
  virtual void allGather(const void* mine, size_t bytes, void* all) const { std::memcpy(all, mine, bytes); }
  /// Every rank's text, in rank order (texts of any lengths); a collective.
  std::vector<std::string> allGatherText(const std::string& mine) const {
    const auto n = static_cast<uint64_t>(mine.size());
    std::vector<uint64_t> sizes(static_cast<size_t>(size()));
    allGather(&n, sizeof n, sizes.data());
    const size_t most = static_cast<size_t>(*std::max_element(sizes.begin(), sizes.end()));
    std::string padded = mine;
    padded.resize(most);
    std::string all(most * sizes.size(), '\0');
    allGather(padded.data(), most, all.data());
    std::vector<std::string> texts;
    for (size_t r = 0; r < sizes.size(); ++r) texts.push_back(all.substr(r * most, static_cast<size_t>(sizes[r])));
    return texts;
  }
};

/// Rank 0 of 1.
inline const Ranks& loneProcess() {
  static const Ranks lone;
  return lone;
}

}  // namespace mechsynth::common
