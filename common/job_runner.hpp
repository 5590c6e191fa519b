// One way to share a job's items (the cases of a comparison, the designs of
// a path index, ...) among the MPI ranks and, within a rank, its threads:
// rank r of R takes items r, r + R, ...; each thread takes the next of its
// rank's items, so a slow item holds up no other. Each item writes its own
// result, so the result does not depend on the schedule.
#pragma once

#include <atomic>
#include <cstdint>
#include <exception>
#include <mutex>

#include "mechsynth/common/errors.hpp"
#include "mechsynth/common/progress.hpp"
#include "mechsynth/common/ranks.hpp"
#include "mechsynth/common/worker_pool.hpp"

namespace mechsynth::common {

/// Who shares a job.
struct JobShare {
  const Ranks* ranks = nullptr;  ///< null: a lone process
  int threads = 1;               ///< threads of this rank
  ProgressBar* bar = nullptr;    ///< counts this rank's items done (null: none)
};

/// How many of `items` rank `rank` of `ranks` takes.
inline int64_t itemsOfRank(int64_t items, int rank, int ranks) {
  return items > rank ? (items - rank - 1) / ranks + 1 : 0;
}

/// Runs this rank's items of `items`: make_worker() gives each thread the
/// callable that does one item with the thread's own state (a simulator, a
/// workspace), called with the item's number among all ranks' items. The
/// first exception stops the rank from taking more and is rethrown once its
/// threads have stopped. With several ranks every rank then learns whether
/// all succeeded (a collective, so every rank must call runJob): one whose
/// own items succeeded throws RankFailure where another failed, so no rank
/// waits for a collective that a failed one will not join. Returns this
/// rank's item count.
template <class MakeWorker>
int64_t runJob(int64_t items, const JobShare& share, MakeWorker&& make_worker) {
  const Ranks& ranks = share.ranks ? *share.ranks : loneProcess();
  const int R = ranks.size();
  const int64_t mine = itemsOfRank(items, ranks.rank(), R);
  std::atomic<int64_t> next{0};
  int64_t done = 0;
  std::mutex m;
  std::exception_ptr error;
  WorkerPool pool(share.threads);
  pool.run([&](int) {
    try {
      auto work = make_worker();
      for (int64_t j = next++; j < mine; j = next++) {
        work(ranks.rank() + j * R);
        std::lock_guard<std::mutex> l(m);
        ++done;
        if (share.bar) share.bar->update(done);
      }
    } catch (...) {
      std::lock_guard<std::mutex> l(m);
      if (!error) error = std::current_exception();
      next = mine;
    }
  });
  if (R > 1 && !ranks.all(!error)) {
    if (error) std::rethrow_exception(error);
    throw RankFailure("another rank failed (its message says why)");
  }
  if (error) std::rethrow_exception(error);
  if (share.bar) share.bar->finish(mine);
  return mine;
}

}  // namespace mechsynth::common
