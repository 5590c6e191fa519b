// A dataset job's folder: claimed for one job (which a rerun resumes), and
// its description (meta.json) and run record (run.json) written at the end.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>

#include "mechsynth/multibody/model/model.hpp"
#include "mechsynth/synth/dataset/dataset.hpp"
#include "mechsynth/synth/dataset/joined_file.hpp"
#include "mechsynth/synth/dataset/parameter_space.hpp"

namespace mechsynth::synth {

/// What makes a job itself: a folder holds one, which a rerun resumes.
struct DatasetJobIdentity {
  std::string model_hash, description;
  int64_t sets = 0;
  double rtol = 0, atol = 0;
};

/// The folder for the job: created, or checked to hold this job and nothing
/// else; stale temporaries of killed writers removed; true if the job is
/// complete already (its files verified), else the chunks' folder made and
/// marked unfinished.
bool claimFolder(const std::filesystem::path& dir, const std::filesystem::path& chunks,
                 const DatasetJobIdentity& job);
/// The counts of a complete job's folder, from its meta.json.
DatasetSummary completedSummary(const std::filesystem::path& dir, DatasetSummary sum);
/// meta.json (what the data is) and run.json (how this run made it).
void writeDatasetDescription(const std::filesystem::path& dir, const multibody::Model& model,
                             const std::string& model_path, const DatasetJobIdentity& job, const DatasetOptions& o,
                             const ParameterSpace& space, const DatasetSummary& sum,
                             const std::array<JoinedChecksum, 3>& params_trajectories_index, int ranks);

}  // namespace mechsynth::synth
