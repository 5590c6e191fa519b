#include "mechsynth/synth/dataset/dataset_folder.hpp"

#include <fstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "mechsynth/common/atomic_file.hpp"
#include "mechsynth/common/errors.hpp"

namespace mechsynth::synth {

namespace fs = std::filesystem;
using common::writeFileAtomically;

namespace {

nlohmann::json jobJson(const DatasetJobIdentity& j) {
  return {{"model_xxh3", j.model_hash}, {"job", j.description}, {"sets", j.sets}, {"rtol", j.rtol}, {"atol", j.atol}};
}

nlohmann::json checksumJson(const JoinedChecksum& c) {
  return {{"bytes", c.bytes}, {"header_bytes", c.header_bytes}, {"data_xxh3", c.data_xxh3}};
}

}  // namespace

bool claimFolder(const fs::path& dir, const fs::path& chunks, const DatasetJobIdentity& identity) {
  const nlohmann::json job = jobJson(identity);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw common::FileError("cannot create '" + dir.string() + "': " + ec.message());
  const fs::path jobFile = dir / "job.json";
  if (fs::exists(jobFile)) {
    std::ifstream in(jobFile);
    nlohmann::json old;
    try {
      in >> old;
    } catch (const std::exception&) {
      old = nullptr;
    }
    if (old.is_object() && old.contains("model_hash") && !old.contains("model_xxh3"))
      throw std::invalid_argument("'" + dir.string() + "' holds a dataset job of an earlier mechsynth (its model "
                                  "named by FNV-1a, its chunks of format 2); choose another --out or remove it");
    if (old != job)
      throw std::invalid_argument("'" + dir.string() + "' holds another dataset job (" +
                               (old.is_object() ? old.value("job", std::string("?")) : std::string("unreadable")) +
                               "); choose another --out or remove it");
  } else {
    // A folder without a job of ours: never overwrite what someone else put there.
    for (const char* f : {"params.npy", "trajectories.npy", "index.npy", "meta.json", "chunks"})
      if (fs::exists(dir / f))
        throw std::invalid_argument("'" + dir.string() + "' holds a " + f +
                                    " that no mechsynth dataset job wrote; choose another --out or remove it");
    writeFileAtomically(jobFile.string(), job.dump(1) + "\n");
  }
  // What writers killed in earlier runs left behind (a kill leaves its temporary files).
  common::removeStaleTemporaries(dir.string());
  common::removeStaleTemporaries(chunks.string());
  if (fs::exists(dir / "meta.json") && !fs::exists(chunks / "incomplete")) {
    // Complete only if its files are what the job wrote, byte for byte.
    try {
      const DatasetReader whole({dir.string()}, DatasetCheck::Full);
    } catch (const std::exception& e) {
      throw std::invalid_argument(std::string(e.what()) + "; the finished dataset is damaged: remove params.npy, "
                                  "trajectories.npy, index.npy and meta.json from '" + dir.string() +
                                  "' to make it again");
    }
    return true;
  }
  fs::create_directories(chunks, ec);
  if (ec) throw common::FileError("cannot create '" + chunks.string() + "': " + ec.message());
  writeFileAtomically((chunks / "incomplete").string(), "chunks of an unfinished job\n");
  return false;
}

DatasetSummary completedSummary(const fs::path& dir, DatasetSummary sum) {
  std::ifstream in(dir / "meta.json");
  nlohmann::json meta;
  in >> meta;
  sum.valid = meta["counts"]["valid"];
  sum.singular = meta["counts"]["singular"];
  for (auto& [k, v] : meta["counts"]["singular_by_cause"].items()) sum.causes[k] = v;
  sum.already_complete = true;
  return sum;
}

void writeDatasetDescription(const fs::path& dir, const multibody::Model& model, const std::string& model_path,
                             const DatasetJobIdentity& job, const DatasetOptions& o, const ParameterSpace& space,
                             const DatasetSummary& sum, const std::array<JoinedChecksum, 3>& files, int ranks) {
  nlohmann::json meta;
  meta["model"] = {{"file", model_path}, {"xxh3", job.model_hash}};
  for (const auto& q : model.parameters())
    meta["parameters"].push_back({{"name", q.name}, {"lower", q.lower}, {"upper", q.upper}, {"step", q.step}});
  std::vector<double> times = o.simulator.times;
  if (times.empty())
    for (int k = 0; k < model.span().samples; ++k)
      times.push_back(model.span().t0 + (model.span().t1 - model.span().t0) * k / (model.span().samples - 1));
  meta["times"] = times;
  for (auto p0 : model.outputs()) meta["outputs"].push_back(model.points()[p0.u()].name);
  const std::string kind = o.mode == DatasetOptions::Mode::Grid ? "grid" : "random";
  meta["sets"] = {{"kind", kind},
                  {"description", space.describe()},
                  {"seed", o.seed},
                  {"shard", o.shard},
                  {"shards", o.shards},
                  {"limit", o.limit},
                  {"index_rule", kind == "grid" ? "set number = feistel(shard + k * shards), a fixed permutation "
                                                     "of the grid (synth/parameter_space.hpp), k = 0, 1, ..."
                                               : "set number = shard + k * shards, k = 0, 1, ..."}};
  meta["counts"] = {{"requested", sum.requested}, {"valid", sum.valid}, {"singular", sum.singular},
                    {"singular_by_cause", sum.causes}};
  meta["files"] = {{"params.npy", "valid x parameters, float64"},
                   {"trajectories.npy", "valid x samples x (2 outputs), float32, x then y"},
                   {"index.npy", "valid, int64: each row's set number"}};
  meta["checksums"] = {{"params.npy", checksumJson(files[0])},
                       {"trajectories.npy", checksumJson(files[1])},
                       {"index.npy", checksumJson(files[2])}};
  meta["tolerances"] = {{"rtol", job.rtol}, {"atol", job.atol}};
  meta["versions"] = {{"mechsynth", "0.1.0"}, {"sundials", multibody::sundialsVersion()}};
  writeFileAtomically((dir / "meta.json").string(), meta.dump(1) + "\n");
  // how this run made it: not the data's description, so apart from meta.json
  const nlohmann::json run{{"threads", o.threads}, {"ranks", ranks}, {"wall_s", sum.wall_s},
                           {"chunks_reused", sum.chunks_reused}, {"chunks_made_by_rank", sum.chunks_made}};
  writeFileAtomically((dir / "run.json").string(), run.dump(1) + "\n");
}

}  // namespace mechsynth::synth
