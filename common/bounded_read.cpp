#include "mechsynth/common/bounded_read.hpp"
#include "mechsynth/common/errors.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>

namespace mechsynth::common {

std::string budgetText(std::size_t budget) {
  if (budget % (1u << 20) == 0) return std::to_string(budget >> 20) + " MiB";
  if (budget % (1u << 10) == 0) return std::to_string(budget >> 10) + " KiB";
  return std::to_string(budget) + " bytes";
}

std::string readFileBounded(const std::string& path, std::size_t budget, const std::string& what) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw InputError(path + ": is a directory, not a " + what);
  const std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path.c_str(), "rb"), &std::fclose);
  if (!f) throw InputError(path + ": cannot read the " + what + " (" + std::strerror(errno) + ")");
  // Read in pieces up to one byte past the budget: a regular file's size
  // could be asked first, but a pipe or a device has none.
  std::string bytes;
  char buf[1 << 16];
  while (bytes.size() <= budget) {
    const std::size_t n = std::fread(buf, 1, sizeof buf, f.get());
    bytes.append(buf, n);
    if (n < sizeof buf) {
      if (std::ferror(f.get())) throw FileError(path + ": cannot read the " + what + " (" + std::strerror(errno) + ")");
      break;
    }
  }
  if (bytes.size() > budget)
    throw InputError(path + ": the " + what + " holds more than " + budgetText(budget) +
                     ", more than any " + what + " mechsynth reads (is it the right file?)");
  return bytes;
}

}  // namespace mechsynth::common
