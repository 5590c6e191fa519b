#include "mechsynth/synth/dataset/dataset.hpp"

#include <chrono>
#include <cstdio>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "mechsynth/common/errors.hpp"
#include "mechsynth/common/folder_lock.hpp"
#include "mechsynth/common/checksum.hpp"
#include "mechsynth/synth/dataset/chunked_run.hpp"
#include "mechsynth/synth/dataset/dataset_folder.hpp"
#include "mechsynth/synth/dataset/parameter_space.hpp"

namespace mechsynth::synth {

namespace fs = std::filesystem;

std::string singularCategory(const multibody::SimulationSummary& s) {
  using multibody::StopReason;
  switch (s.reason) {
    case StopReason::DegenerateGeometry:
    case StopReason::SingularAtStart:
    case StopReason::SingularConfiguration:
    case StopReason::IntegratorFailure: return multibody::stopReasonName(s.reason);
    default: return "other failure";  // (the names meta.json has always used)
  }
}

bool DatasetOptions::isValid(std::string* why) const {
  auto fail = [why](const char* what) { return common::invalid(why, what); };
  if (shards < 1 || shard < 0 || shard >= shards) return fail("shard must be K/M with 0 <= K < M");
  if (threads < 1) return fail("threads must be at least 1");
  if (chunk < 1) return fail("chunk must be at least 1");
  if (mode == Mode::Random && random_count < 0) return fail("the number of random sets must not be negative");
  if (std::string s; !simulator.isValid(&s)) return common::invalid(why, "simulator options: " + s);
  return true;
}

std::string DatasetSummary::briefReport() const {
  std::ostringstream os;
  os << "sets " << requested << ", valid " << valid << ", singular " << singular;
  for (const auto& [cause, n] : causes) os << " (" << cause << ": " << n << ")";
  os << "; " << chunks << " chunks, " << chunks_reused << " reused";
  if (chunks_made.size() > 1) {  // how the ranks shared them (they help each other at the end)
    os << ", made by the ranks";
    for (size_t r = 0; r < chunks_made.size(); ++r) os << (r ? " + " : " ") << chunks_made[r];
  }
  os << "; " << wall_s << " s";
  return os.str();
}

std::string DatasetOptions::describe() const {
  std::ostringstream os;
  os << (mode == Mode::Grid ? "grid" : "random " + std::to_string(random_count) + " seed " + std::to_string(seed))
     << ", shard " << shard << "/" << shards << ", limit " << limit << ", chunk " << chunk;
  return os.str();
}

namespace {

// The job's shape from the options; std::invalid_argument for options that make none.
ChunkedJob shapeOf(const multibody::Model& model, const DatasetOptions& o, const ParameterSpace& space,
                   const common::Ranks& ranks) {
  // ceil((size - shard) / shards), without overflow for a size near 2^63
  const int64_t inShard = space.size() > o.shard ? (space.size() - o.shard - 1) / o.shards + 1 : 0;
  const int64_t total = o.limit >= 0 ? std::min(inShard, o.limit) : inShard;
  // The job keeps a few bytes per chunk in memory: bound it (10^12 sets are
  // some 10^5 machine-years of simulation; shards cut a larger job).
  constexpr int64_t kMostSets = 1'000'000'000'000;
  if (total > kMostSets)
    throw std::invalid_argument("the job has " + std::to_string(total) + " sets, more than the 10^12 one folder "
                                "holds; cut it with --shard K/M or --limit N");
  const fs::path dir(o.out);
  const auto nt = static_cast<int64_t>(o.simulator.times.empty() ? model.span().samples : o.simulator.times.size());
  const int64_t width = 2 * static_cast<int64_t>(model.outputs().size());  // x, y of each output point
  return {model, o, space, ranks, dir, dir / "chunks", total, model.np(), nt, width, (total + o.chunk - 1) / o.chunk};
}

}  // namespace

DatasetSummary generateDataset(const multibody::Model& model, const std::string& model_text,
                               const std::string& model_path, const DatasetOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  if (std::string why; !o.isValid(&why)) throw std::invalid_argument(why);
  if (model.outputs().empty()) throw std::invalid_argument("the model has no output point to store");
  const ParameterSpace space = o.mode == DatasetOptions::Mode::Grid
                                   ? ParameterSpace::grid(model)
                                   : ParameterSpace::random(model, o.random_count, o.seed);
  const common::Ranks& ranks = o.ranks ? *o.ranks : common::loneProcess();
  const ChunkedJob job = shapeOf(model, o, space, ranks);
  const auto tolerances = o.simulator.resolved(model);
  const DatasetJobIdentity identity{textHash(model_text), o.describe(), job.total, tolerances.rtol, tolerances.atol};
  DatasetSummary sum;
  sum.requested = job.total;
  sum.chunks = job.nchunks;
  // Rank 0 claims the folder (the others would race it on the same files)
  // and holds its lock to the end; they wait to hear whether it could, and
  // whether the job is done already.
  std::exception_ptr setUpError;
  std::optional<common::FolderLock> folderLock;
  bool complete = false;
  if (ranks.root()) {
    try {
      folderLock.emplace(job.dir.string(), "dataset run");
      complete = claimFolder(job.dir, job.chunks, identity);
    } catch (...) {
      setUpError = std::current_exception();
    }
  }
  if (!ranks.all(!setUpError)) {
    if (setUpError) std::rethrow_exception(setUpError);
    throw common::RankFailure("rank 0 could not take '" + job.dir.string() + "' for the job (its message says why)");
  }
  if (!ranks.all(!(ranks.root() && complete))) return completedSummary(job.dir, sum);  // rank 0 found it complete
  const auto files = runChunks(job, sum);
  sum.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!files) return sum;  // another rank's: rank 0 describes the job
  writeDatasetDescription(job.dir, model, model_path, identity, o, space, sum, *files, ranks.size());
  // The final files are in place: the chunks are no longer needed.
  fs::remove(job.chunks / "incomplete");
  std::error_code ec;
  if (!o.keep_chunks) fs::remove_all(job.chunks, ec);
  return sum;
}

std::string textHash(const std::string& text) { return common::xxh3Hex(text); }

}  // namespace mechsynth::synth
