// One writer per folder: a second lock is refused naming the holder, and the
// lock is free again once its holder lets go.
#include <doctest/doctest.h>

#include <unistd.h>

#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>

#include "mechsynth/common/folder_lock.hpp"
#include "scratch_folder.hpp"

using mechsynth::common::FolderLock;

TEST_CASE("a folder lock: made with its folder, refused to a second taker naming the holder, free once let go") {
  const std::string dir = (mechsynth::testing::scratchFolder("mechsynth_lock") / "a" / "b").string();
  std::optional<FolderLock> first;
  first.emplace(dir, "job");
  CHECK(std::filesystem::is_directory(dir));
  // flock's locks belong to open files: a second open in this process conflicts as another process would
  const std::string says = "'" + dir + "' is being written by another job (process " + std::to_string(::getpid()) +
                           "); wait for it to finish, or choose another --out";
  CHECK_THROWS_WITH_AS(FolderLock(dir, "job"), says.c_str(), std::invalid_argument);
  first.reset();
  CHECK_NOTHROW(FolderLock(dir, "job"));
}
