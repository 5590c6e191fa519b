// MPI for the command line: started when mechsynth runs under mpirun (or
// any launcher that sets OpenMPI's or PMIx's rank variables), never for a
// plain run, so a lone process needs no MPI runtime (and may run as root).
// A build without MPI (MECHSYNTH_WITH_MPI undefined) is always a lone process.
#pragma once

#include "mechsynth/common/ranks.hpp"

namespace mechsynth::apps {

/// MPI_Init when launched by mpirun; call first in main.
void startRanks(int& argc, char**& argv);
/// MPI_Finalize, if started.
void stopRanks();
/// Ends every rank (MPI_Abort) with `code`, when there are others to end: a
/// rank that fails alone would leave the others waiting in a collective.
void abortOtherRanks(int code);
/// The ranks of this run (rank 0 of 1 without MPI).
const common::Ranks& worldRanks();

}  // namespace mechsynth::apps
