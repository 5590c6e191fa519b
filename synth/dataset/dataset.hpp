// Training sets at scale: every parameter set of a grid or of seeded random
// draws simulated by the multibody engine, singular ones dropped and counted
// by cause, the rest stored as .npy for numpy and for the trainer.
//
// The job is cut into chunks of consecutive sets (of this shard). Worker
// threads take chunk numbers from a shared counter, each with its own
// Simulator, and write each finished chunk atomically with a checksum, so
// memory stays bounded (threads x chunk) and a killed run resumes from the
// chunks on disk. The chunks are then joined in order into the final files,
// so the output does not depend on the thread count. Under MPI the ranks
// share one job: rank r's list is the chunks k = r mod the ranks (into the
// same folder, which must be shared); a rank done with its list makes the
// others' from their ends (skipping those whose files are there), and rank 0
// joins them all in order as their files appear; the files are byte for byte
// those of one process, and a rerun with any number of ranks or threads
// resumes from the chunks on disk.
// A shard K/M takes the positions K mod M of the sets' order (for a grid, a
// fixed permutation that spreads every shard over the whole grid): M jobs
// each make one, and a reader takes the M folders together.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "mechsynth/multibody/integrator/simulator.hpp"
#include "mechsynth/common/npy.hpp"
#include "mechsynth/common/ranks.hpp"
#include "mechsynth/surrogate/training_data.hpp"

namespace mechsynth::synth {

inline multibody::SimulatorOptions datasetSimulatorOptions() {
  auto o = multibody::SimulatorOptions::outputsOnly();
  o.rtol = 3e-7;  // atol: rtol times the model's size
  return o;
}

struct DatasetOptions {
  enum class Mode { Grid, Random } mode = Mode::Random;
  int64_t random_count = 0;  ///< Random: number of draws
  uint64_t seed = 1;         ///< Random: seed
  std::string out;           ///< output folder
  int threads = 1;
  int shard = 0, shards = 1;  ///< take sets with number = shard (mod shards)
  int64_t limit = -1;         ///< at most this many sets of the shard (-1: all)
  int64_t chunk = 4096;       ///< sets per chunk file
  bool progress = true;       ///< progress bar on stderr
  bool keep_chunks = false;   ///< keep the chunk files after joining
  const common::Ranks* ranks = nullptr;  ///< the processes sharing the job (null: this one alone)
  /// E alone is stored, as float32 (rounding 1e-5 mm at 200 mm): rtol 3e-7
  /// keeps it within 1e-4 mm of the closed form, the dataset test's bound
  /// (docs/engineering-notes.md has the measurements).
  multibody::SimulatorOptions simulator = datasetSimulatorOptions();
  std::string describe() const;
  /// Whether the options make a job (a shard K/M with 0 <= K < M, threads
  /// and chunk size positive, valid simulator options); why not in *why.
  bool isValid(std::string* why) const;
};

/// What the run did is in DatasetSummary and in the folder's run.json
/// (threads, ranks, time, chunks reused), not in meta.json: the files that
/// describe the data are the same however it was made.
struct DatasetSummary {
  int64_t requested = 0, valid = 0, singular = 0;
  std::map<std::string, int64_t> causes;  ///< singular sets by cause
  int64_t chunks = 0, chunks_reused = 0;
  /// Chunks each rank simulated, by rank: their sum exceeds the chunks not
  /// reused by the few that two ranks made alike where a rank helping
  /// another met it in its list.
  std::vector<int64_t> chunks_made;
  double wall_s = 0.0;
  bool already_complete = false;
  /// One line for people: the counts, the chunks, the time.
  std::string briefReport() const;
};

/// Runs (or resumes) the job. Throws std::invalid_argument for options that
/// make no job or a folder that holds another job, common::FileError for a
/// folder or file that cannot be written (a full disk among them), and
/// common::RankFailure where another rank failed.
/// Under ranks, a collective: every rank calls it with the same options; the
/// summary's counts are rank 0's (the whole job's).
DatasetSummary generateDataset(const multibody::Model& model, const std::string& model_text,
                               const std::string& model_path, const DatasetOptions& options);

/// The singular-set category of a run's summary ("dead centre", "degenerate", ...).
std::string singularCategory(const multibody::SimulationSummary& s);

/// How much of a dataset folder is checked when it is opened. Header: the
/// files' sizes against meta.json, the arrays' shapes and counts, every value
/// finite. Full: also the XXH3 checksum of each file's data, the bytes after
/// its header (meta.json "checksums"; what `xxhsum -H3` prints of them), which
/// catches a flipped byte anywhere in the data (the header's fields are
/// checked one by one; folders of earlier versions: the whole file's).
enum class DatasetCheck { Header, Full };

/// One or more dataset folders read as one, memory-mapped (never loaded
/// whole); the folders must come from the same linkage file.
class DatasetReader final : public surrogate::TrainingData {
 public:
  /// Throws std::invalid_argument naming the folder, the file and the fault.
  explicit DatasetReader(const std::vector<std::string>& folders, DatasetCheck check = DatasetCheck::Full);
  int64_t size() const override { return size_; }
  int parameters() const { return params_; }
  /// Per set: samples x 2, the first output point's x and y (what training
  /// and synthesis fit; a dataset may store more outputs).
  int64_t trajectoryFloats() const override { return traj_; }
  /// Row i: its parameters (P doubles), first output's trajectory (T x 2 floats) and index.
  const double* params(int64_t i) const override;
  const float* trajectory(int64_t i) const override;
  int64_t index(int64_t i) const;
  const std::vector<std::string>& parameterNames() const { return names_; }
  const std::vector<double>& lower() const { return lower_; }  ///< the parameters' ranges
  const std::vector<double>& upper() const { return upper_; }
  const std::string& modelFile() const { return model_file_; }  ///< as given to `mechsynth dataset`
  /// Whether the data was made from this linkage text (its hash, XXH3-64;
  /// an earlier mechsynth's folders, FNV-1a).
  bool madeFrom(const std::string& model_text) const;

 private:
  struct Part {
    common::NpyArray params, trajectories, index;
    int64_t first;
  };
  const Part& part(int64_t i, int64_t& local) const;
  /// Folder f, checked, as the next part; `first` names the first folder in messages.
  void addFolder(const std::string& f, const std::string& first, DatasetCheck check);
  void gatherFirstOutput();
  void requireDisjoint() const;
  std::vector<Part> parts_;
  std::vector<std::string> names_;
  std::vector<double> lower_, upper_;
  std::string model_file_, model_hash_;
  int64_t size_ = 0, traj_ = 0;
  int64_t row_ = 0, width_ = 0;      // a stored set's floats; 2 x the outputs stored
  std::vector<float> first_output_;  // (size x traj) when more than one output is stored
  int params_ = 0;
};

}  // namespace mechsynth::synth

namespace mechsynth::synth {
/// XXH3-64 of a text as 16 hex digits (the dataset's model hash).
std::string textHash(const std::string& text);
}  // namespace mechsynth::synth
