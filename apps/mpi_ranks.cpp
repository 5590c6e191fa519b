#include "apps/mpi_ranks.hpp"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <thread>

#ifdef MECHSYNTH_WITH_MPI
// the C API only: OpenMPI's (deprecated) C++ bindings need a library we do not link
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>
#endif

namespace mechsynth::apps {

namespace {

#ifdef MECHSYNTH_WITH_MPI
bool started = false;

// Waits for a collective without spinning a core: MPI's blocking calls poll
// at 100 % CPU, and a rank that waits (for rank 0's join of a dataset, for
// the slowest rank in training) would take the core the others' work and the
// kernel's writeback need. It polls for 20 ms (a training step's waits are
// shorter, and sleeping in them slows the step), then sleeps an eighth of the
// time waited so far (at most 1 ms): in long waits 1 ms more latency at
// most, next to no CPU.
void await(MPI_Request& request) {
  using clock = std::chrono::steady_clock;
  const auto start = clock::now();
  for (int done = 0;;) {
    MPI_Test(&request, &done, MPI_STATUS_IGNORE);
    if (done) return;
    const auto waited = clock::now() - start;
    if (waited > std::chrono::milliseconds(20))
      std::this_thread::sleep_for(std::min<clock::duration>(waited / 8, std::chrono::milliseconds(1)));
  }
}

class MpiRanks final : public common::Ranks {
 public:
  MpiRanks() {
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
  }
  int rank() const override { return rank_; }
  int size() const override { return size_; }
  bool all(bool mine) const override {
    int in = mine ? 1 : 0, out = 0;
    MPI_Request request;
    MPI_Iallreduce(&in, &out, 1, MPI_INT, MPI_LAND, MPI_COMM_WORLD, &request);
    await(request);
    return out != 0;
  }
  void allGather(const void* mine, size_t bytes, void* all) const override {
    MPI_Request request;
    MPI_Iallgather(mine, static_cast<int>(bytes), MPI_BYTE, all, static_cast<int>(bytes), MPI_BYTE, MPI_COMM_WORLD,
                   &request);
    await(request);
  }

 private:
  int rank_ = 0, size_ = 1;
};

// Set by mpirun (OpenMPI) or a PMIx launcher for every rank it starts.
bool launchedByMpirun() {
  return std::getenv("OMPI_COMM_WORLD_SIZE") != nullptr || std::getenv("PMIX_RANK") != nullptr ||
         std::getenv("PMI_RANK") != nullptr;
}
#endif

}  // namespace

void startRanks(int& argc, char**& argv) {
#ifdef MECHSYNTH_WITH_MPI
  if (!launchedByMpirun()) return;
  int threading = 0;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &threading);  // worker threads never call MPI
  started = true;
#else
  (void)argc, (void)argv;
#endif
}

void stopRanks() {
#ifdef MECHSYNTH_WITH_MPI
  if (started) MPI_Finalize();
  started = false;
#endif
}

void abortOtherRanks(int code) {
#ifdef MECHSYNTH_WITH_MPI
  if (started && worldRanks().size() > 1) MPI_Abort(MPI_COMM_WORLD, code);
#else
  (void)code;
#endif
}

const common::Ranks& worldRanks() {
#ifdef MECHSYNTH_WITH_MPI
  if (started) {
    static const MpiRanks world;
    return world;
  }
#endif
  return common::loneProcess();
}

}  // namespace mechsynth::apps
