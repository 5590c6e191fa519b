// How a run fails, and the exit code the command line gives it: one
// taxonomy, the code derived from the kind.
//   2  the input is at fault, the user's to fix: a bad file, option or value
//      (std::invalid_argument, InputError) or a file or folder that cannot be
//      read, written or trusted (FileError)
//   3  a valid model the numerics cannot carry through (NumericalFailure), or
//      a job another MPI rank failed (RankFailure: that rank's message says why)
//   4  anything else: a defect of mechsynth, reported as one
#pragma once

#include <stdexcept>
#include <string>

namespace mechsynth::common {

/// A file or folder that cannot be read, written, locked or trusted (damaged, truncated).
struct FileError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// A valid model whose numerics fail (the integrator, a projection).
struct NumericalFailure : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// The job failed on another MPI rank, whose own message says why.
struct RankFailure : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// For an options struct's isValid(why): says what in *why (when given) and returns false.
inline bool invalid(std::string* why, const std::string& what) {
  if (why) *why = what;
  return false;
}

}  // namespace mechsynth::common
