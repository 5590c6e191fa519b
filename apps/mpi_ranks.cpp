#include "apps/mpi_ranks.hpp"

#include <cstdlib>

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
    MPI_Allreduce(&in, &out, 1, MPI_INT, MPI_LAND, MPI_COMM_WORLD);
    return out != 0;
  }
  void allGather(const void* mine, size_t bytes, void* all) const override {
    MPI_Allgather(mine, static_cast<int>(bytes), MPI_BYTE, all, static_cast<int>(bytes), MPI_BYTE, MPI_COMM_WORLD);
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
