// A progress bar on stderr with rate and ETA. On a terminal it redraws one
// line; otherwise (CI, logs) it prints a line every few seconds.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>

namespace mechsynth::common {

class ProgressBar {
 public:
  ProgressBar(std::string what, int64_t total, bool enabled = true);
  /// Shows `done` of the total (cheap to call often: it throttles itself).
  void update(int64_t done);
  /// The final line.
  void finish(int64_t done);

 private:
  void draw(int64_t done, bool final);
  std::string what_;
  int64_t total_;
  bool enabled_, tty_;
  std::chrono::steady_clock::time_point start_, last_;
};

}  // namespace mechsynth::common
