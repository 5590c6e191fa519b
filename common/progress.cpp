#include "mechsynth/common/progress.hpp"

#include <unistd.h>

#include <cstdio>

namespace mechsynth::common {

ProgressBar::ProgressBar(std::string what, int64_t total, bool enabled)
    : what_(std::move(what)),
      total_(total),
      enabled_(enabled),
      tty_(::isatty(2) != 0),
      start_(std::chrono::steady_clock::now()),
      last_(start_) {}

void ProgressBar::update(int64_t done) {
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  if (now - last_ < (tty_ ? std::chrono::milliseconds(200) : std::chrono::milliseconds(5000))) return;
  last_ = now;
  draw(done, false);
}

void ProgressBar::finish(int64_t done) {
  if (enabled_) draw(done, true);
}

void ProgressBar::draw(int64_t done, bool final) {
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double rate = s > 0 ? static_cast<double>(done) / s : 0.0;
  const double frac = total_ > 0 ? static_cast<double>(done) / static_cast<double>(total_) : 1.0;
  const double eta = rate > 0 ? static_cast<double>(total_ - done) / rate : 0.0;
  constexpr int width = 30;
  char bar[width + 1];
  for (int k = 0; k < width; ++k) bar[k] = k < static_cast<int>(frac * width) ? '#' : '.';
  bar[width] = 0;
  std::fprintf(stderr, "%s%s [%s] %5.1f%% %lld/%lld, %.0f/s, %s %.0f s%s", tty_ ? "\r" : "", what_.c_str(), bar,
               100 * frac, static_cast<long long>(done), static_cast<long long>(total_), rate,
               final ? "took" : "ETA", final ? s : eta, (final || !tty_) ? "\n" : "");
  std::fflush(stderr);
}

}  // namespace mechsynth::common
