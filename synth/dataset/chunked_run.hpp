// A dataset job's simulation: its chunks made on this rank's threads (the
// ones done by an earlier run reused), and joined by rank 0 into the final
// .npy files while they run. chunked_run.cpp says how the ranks share them.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>

#include "mechsynth/common/ranks.hpp"
#include "mechsynth/multibody/model/model.hpp"
#include "mechsynth/synth/dataset/dataset.hpp"
#include "mechsynth/synth/dataset/joined_file.hpp"
#include "mechsynth/synth/dataset/parameter_space.hpp"

namespace mechsynth::synth {

/// The job's shape, as every rank computes it alike.
struct ChunkedJob {
  const multibody::Model& model;
  const DatasetOptions& options;
  const ParameterSpace& space;
  const common::Ranks& ranks;
  std::filesystem::path dir, chunks;  ///< the folder and its chunks' folder
  int64_t total = 0, P = 0, nt = 0, width = 0;  ///< sets, parameters, instants, coordinates per instant
  int64_t nchunks = 0;
};

/// Runs the job's chunks (a collective under ranks), filling sum's counts.
/// On rank 0 the final files are then in place and their checksums are
/// returned; the other ranks return nothing. Throws on this rank's failure,
/// and RankFailure on another's (a rerun resumes from the chunks done).
std::optional<std::array<JoinedChecksum, 3>> runChunks(const ChunkedJob& job, DatasetSummary& sum);

}  // namespace mechsynth::synth
