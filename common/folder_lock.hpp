// One writer per output folder: an exclusive lock on FOLDER/.lock for as long
// as a job writes there. A second run into the same folder is refused at its
// start, naming the process that holds it, instead of dying half-way when
// the first one tidies its files. The system drops the lock when the holder
// exits or is killed, so a killed job's rerun takes it again and resumes.
// (The ranks of one MPI job share their folder: rank 0 holds the lock.)
#pragma once

#include <string>

namespace mechsynth::common {

class FolderLock {
 public:
  /// Makes the folder if need be. Throws std::invalid_argument ("'dir' is
  /// being written by another WHAT (process N) ...") when another process
  /// holds it, std::runtime_error when the lock file cannot be made.
  FolderLock(const std::string& dir, const std::string& what);
  ~FolderLock();
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

 private:
  int fd_ = -1;
};

}  // namespace mechsynth::common
