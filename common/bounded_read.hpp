// Reading a whole input file with a size budget: a file larger than the
// budget, /dev/zero or an endless pipe is a clear error after reading at most
// budget + 1 bytes, never gigabytes of memory and then std::bad_alloc.
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>

namespace mechsynth::common {

/// A missing or unreadable input, one over its budget, a directory given as a
/// file: the user's to fix.
struct InputError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

/// Limits on what one input may hold; each keeps its reader within well
/// under a gigabyte of memory and a second or two of work.
inline constexpr std::size_t kLinkageFileBudget = 4u << 20;   ///< a linkage file: 4 MiB
inline constexpr std::size_t kTargetFileBudget = 64u << 20;   ///< a target CSV: 64 MiB (~2 M points)
inline constexpr std::size_t kNetworkFileBudget = 64u << 20;  ///< a network: 64 MiB (16 M weights)

/// The file's bytes. Throws InputError "PATH: is a directory, not a WHAT",
/// "PATH: cannot read the WHAT (reason)" or "PATH: the WHAT holds more than
/// N MiB ..."; std::runtime_error for a read that fails half-way.
std::string readFileBounded(const std::string& path, std::size_t budget, const std::string& what);

/// "4 MiB", "64 MiB": a budget as the messages show it.
std::string budgetText(std::size_t budget);

}  // namespace mechsynth::common
