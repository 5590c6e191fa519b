// Atomic writes never destroy what is at the path: a symlink stays a symlink
// (its target is replaced), a FIFO and a device node are written through and
// stay what they are, a directory is refused; a killed writer's temporary
// files are removed once it is gone, a running one's are left.
#include <doctest/doctest.h>

#include <signal.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "mechsynth/common/atomic_file.hpp"
#include "scratch_folder.hpp"

namespace fs = std::filesystem;
using mechsynth::common::AtomicFile;
using mechsynth::common::removeStaleTemporaries;
using mechsynth::common::writeFileAtomically;

namespace {

fs::path scratch(const std::string& name) {
  const fs::path d = mechsynth::testing::scratchFolder("mechsynth_atomic") / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

TEST_CASE("atomic writes: a regular file is replaced whole, a symlink's target is replaced and the link kept") {
  const fs::path d = scratch("link");
  writeFileAtomically((d / "a.txt").string(), "first");
  writeFileAtomically((d / "a.txt").string(), "second");
  CHECK(slurp(d / "a.txt") == "second");
  fs::create_symlink("a.txt", d / "link.txt");
  writeFileAtomically((d / "link.txt").string(), "through the link");
  CHECK(fs::is_symlink(fs::symlink_status(d / "link.txt")));
  CHECK(slurp(d / "a.txt") == "through the link");
  fs::create_symlink("not_yet.txt", d / "dangling.txt");  // a link to a file still to be made
  writeFileAtomically((d / "dangling.txt").string(), "made");
  CHECK(fs::is_symlink(fs::symlink_status(d / "dangling.txt")));
  CHECK(slurp(d / "not_yet.txt") == "made");
  int left = 0;
  for (const auto& e : fs::directory_iterator(d)) left += e.path().string().find(".tmp.") != std::string::npos;
  CHECK(left == 0);
}

TEST_CASE("atomic writes: a FIFO and a device node are written through, never replaced, a directory is refused") {
  const fs::path d = scratch("special");
  const fs::path fifo = d / "pipe";
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  std::string got;
  std::thread reader([&] { got = slurp(fifo); });
  writeFileAtomically(fifo.string(), "down the pipe\n");
  reader.join();
  CHECK(got == "down the pipe\n");
  CHECK(fs::is_fifo(fs::status(fifo)));
  // a device node of our own (/dev/null's numbers), never the system's /dev
  const fs::path null = d / "null";
  if (::mknod(null.c_str(), S_IFCHR | 0600, makedev(1, 3)) == 0) {
    writeFileAtomically(null.string(), "gone");
    CHECK(fs::is_character_file(fs::status(null)));
    AtomicFile f(null.string());
    CHECK(f.writesThrough());
    f.write("abc");
    CHECK_THROWS_WITH_AS(f.overwrite(0, "x"), doctest::Contains("rewrite"), std::runtime_error);
  } else {
    MESSAGE("mknod not permitted here: the device case is covered by the FIFO's path");
  }
  CHECK_THROWS_WITH_AS(writeFileAtomically(d.string(), "x"), doctest::Contains("directory"), std::invalid_argument);
  CHECK(fs::is_directory(d));
}

TEST_CASE("a killed writer's temporary files are removed, a live one's kept") {
  const fs::path d = scratch("stale");
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  ::waitpid(child, nullptr, 0);  // a process id that no longer runs
  std::ofstream(d / ("params.npy.tmp." + std::to_string(child) + ".0")) << "dead writer";
  std::ofstream(d / ("params.npy.tmp." + std::to_string(::getpid()) + ".7")) << "this writer";
  std::ofstream(d / "notes.tmp.txt") << "someone's file";
  CHECK(removeStaleTemporaries(d.string()) == 1);
  CHECK_FALSE(fs::exists(d / ("params.npy.tmp." + std::to_string(child) + ".0")));
  CHECK(fs::exists(d / ("params.npy.tmp." + std::to_string(::getpid()) + ".7")));
  CHECK(fs::exists(d / "notes.tmp.txt"));
}
