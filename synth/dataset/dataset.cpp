#include "synth/dataset/dataset.hpp"

#include "surrogate/bytes.hpp"

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <chrono>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <nlohmann/json.hpp>

#include "common/atomic_file.hpp"
#include "common/checksum.hpp"
#include "common/folder_lock.hpp"
#include "synth/dataset/parameter_space.hpp"
#include "common/progress.hpp"
#include "common/errors.hpp"

namespace fs = std::filesystem;

namespace mechsynth::synth {

using common::AtomicFile;
using common::writeFileAtomically;

using multibody::Model;
using multibody::SimulationResult;
using multibody::Simulator;

namespace {

using surrogate::fnv1a;

constexpr char kChunkMagic[8] = {'M', 'S', 'C', 'H', 'U', 'N', 'K', '2'};

// The chunks' checksum, against torn or damaged files (not an adversary):
// 64-bit words in four independent lanes, some 10x faster than byte-wise
// FNV-1a, which took 7 % of the job (the grid's chunks hold 16 GB).
uint64_t checksum(const char* data, size_t n) {
  constexpr uint64_t kMul = 0x9E3779B97F4A7C15ull;
  uint64_t lane[4] = {0x243F6A8885A308D3ull, 0x13198A2E03707344ull, 0xA4093822299F31D0ull, 0x082EFA98EC4E6C89ull};
  size_t i = 0;
  for (; i + 32 <= n; i += 32)
    for (int k = 0; k < 4; ++k) {
      uint64_t w;
      std::memcpy(&w, data + i + 8 * k, 8);
      lane[k] = (lane[k] ^ w) * kMul;
      lane[k] ^= lane[k] >> 29;
    }
  uint64_t h = fnv1a(data + i, n - i) ^ n;
  for (uint64_t l : lane) h = (h ^ l) * kMul, h ^= h >> 31;
  return h;
}

std::string hex(uint64_t h) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

// One finished chunk: the valid sets of positions [first, first + count) of this shard.
struct Chunk {
  int64_t first = 0, count = 0;
  std::vector<int64_t> index;
  std::vector<double> params;
  std::vector<float> traj;
  std::map<std::string, int64_t> causes;
  int64_t valid() const { return static_cast<int64_t>(index.size()); }
};

// A chunk file read back: its header, and its bytes, in which index[],
// params[] and traj[] follow one another from payload_at.
struct ChunkFile {
  int64_t first = 0, count = 0, valid = 0;
  std::map<std::string, int64_t> causes;
  std::string bytes;
  size_t payload_at = 0;
};

// Binary layout: magic, first, count, valid, P, T2, ncauses, {len, name, n}...,
// index[valid], params[valid*P], traj[valid*T2], checksum() of all that.
std::string encode(const Chunk& c, int64_t P, int64_t T2) {
  std::string b(kChunkMagic, 8);
  size_t bytes = 8 + 6 * 8 + 8 + c.index.size() * 8 + c.params.size() * 8 + c.traj.size() * 4;
  for (const auto& [name, n] : c.causes) bytes += 16 + name.size();
  b.reserve(bytes);  // one copy of the payload, not the doublings of a growing string
  auto put = [&](int64_t v) { b.append(reinterpret_cast<const char*>(&v), 8); };
  put(c.first), put(c.count), put(c.valid()), put(P), put(T2), put(static_cast<int64_t>(c.causes.size()));
  for (const auto& [name, n] : c.causes) {
    put(static_cast<int64_t>(name.size()));
    b += name;
    put(n);
  }
  b.append(reinterpret_cast<const char*>(c.index.data()), c.index.size() * 8);
  b.append(reinterpret_cast<const char*>(c.params.data()), c.params.size() * 8);
  b.append(reinterpret_cast<const char*>(c.traj.data()), c.traj.size() * 4);
  const uint64_t h = checksum(b.data(), b.size());
  b.append(reinterpret_cast<const char*>(&h), 8);
  return b;
}

// Reads a chunk file; false if it is missing, truncated, foreign or corrupt
// (then it is simply computed again).
bool decode(const fs::path& path, int64_t P, int64_t T2, ChunkFile& c) {
  std::error_code ec;
  const auto size = fs::file_size(path, ec);
  std::ifstream in(path, std::ios::binary);
  if (ec || !in) return false;
  std::string b(static_cast<size_t>(size), '\0');
  if (!in.read(b.data(), static_cast<std::streamsize>(size))) return false;
  if (b.size() < 8 + 6 * 8 + 8 || std::memcmp(b.data(), kChunkMagic, 8) != 0) return false;
  uint64_t h = 0;
  std::memcpy(&h, b.data() + b.size() - 8, 8);
  if (checksum(b.data(), b.size() - 8) != h) return false;
  size_t pos = 8;
  auto get = [&](int64_t& v) {
    if (pos + 8 > b.size() - 8) return false;
    std::memcpy(&v, b.data() + pos, 8);
    pos += 8;
    return true;
  };
  int64_t p = 0, t2 = 0, ncauses = 0;
  if (!get(c.first) || !get(c.count) || !get(c.valid) || !get(p) || !get(t2) || !get(ncauses)) return false;
  if (p != P || t2 != T2 || c.valid < 0 || c.valid > c.count || ncauses < 0 || ncauses > 64) return false;
  c.causes.clear();
  for (int64_t k = 0; k < ncauses; ++k) {
    int64_t len = 0, n = 0;
    if (!get(len) || len < 0 || pos + static_cast<size_t>(len) > b.size()) return false;
    std::string name = b.substr(pos, static_cast<size_t>(len));
    pos += static_cast<size_t>(len);
    if (!get(n)) return false;
    c.causes[name] = n;
  }
  const size_t need = static_cast<size_t>(c.valid) * (8 + 8 * static_cast<size_t>(P) + 4 * static_cast<size_t>(T2));
  if (pos + need + 8 != b.size()) return false;
  c.payload_at = pos;
  c.bytes = std::move(b);
  return true;
}

// One of the final .npy files as the join writes it: a header sized for the
// largest count (the final one replaces it at the end), then the rows, hashed
// as they go (meta.json's checksum of the data: reading 4 GB back afterwards
// took a second) and sent to disk every 64 MB (the commit's sync, which took
// 1.4 s more, then finds them there). Both were the job's serial tail.
class JoinedFile {
 public:
  JoinedFile(const fs::path& path, common::NpyType type, const std::vector<int64_t>& largest)
      : file_(path.string()), type_(type), header_(common::npyHeader(type, largest)) {
    file_.write(header_);
  }
  void append(const char* data, size_t bytes) {
    file_.write(data, bytes);
    hash_.update(data, bytes);
    data_ += bytes, unsent_ += bytes;
    if (unsent_ >= (size_t{64} << 20)) file_.startWriteback(), unsent_ = 0;
  }
  /// The header of the final shape (no longer than the first), then the file into place.
  void commit(const std::vector<int64_t>& shape) {
    file_.overwrite(0, common::npyHeader(type_, shape, header_.size()));
    file_.commit();
  }
  /// How meta.json describes it: `tail -c +(header_bytes + 1) FILE | xxhsum -H3` prints data_xxh3.
  nlohmann::json checksum() const {
    return {{"bytes", header_.size() + data_}, {"header_bytes", header_.size()}, {"data_xxh3", hash_.hex()}};
  }

 private:
  AtomicFile file_;
  common::NpyType type_;
  std::string header_;
  common::Xxh3Stream hash_;
  size_t data_ = 0, unsent_ = 0;
};

fs::path chunkPath(const fs::path& dir, int64_t k) {
  char name[32];
  std::snprintf(name, sizeof name, "chunk_%08lld.bin", static_cast<long long>(k));
  return dir / name;
}

}  // namespace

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

namespace {

// The folder for the job: created, or checked to hold this job (which a
// rerun resumes) and nothing else; stale temporaries of killed writers
// removed; true if the job is complete already (its files verified), else
// the chunks' folder made and marked unfinished.
bool claimFolder(const fs::path& dir, const fs::path& chunks, const nlohmann::json& job) {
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

}  // namespace

std::string DatasetOptions::describe() const {
  std::ostringstream os;
  os << (mode == Mode::Grid ? "grid" : "random " + std::to_string(random_count) + " seed " + std::to_string(seed))
     << ", shard " << shard << "/" << shards << ", limit " << limit << ", chunk " << chunk;
  return os.str();
}

DatasetSummary generateDataset(const Model& model, const std::string& model_text, const std::string& model_path,
                               const DatasetOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  if (o.shards < 1 || o.shard < 0 || o.shard >= o.shards) throw std::invalid_argument("shard must be K/M with 0 <= K < M");
  if (o.threads < 1) throw std::invalid_argument("threads must be at least 1");
  if (o.chunk < 1) throw std::invalid_argument("chunk must be at least 1");
  if (model.outputs().empty()) throw std::invalid_argument("the model has no output point to store");
  const ParameterSpace space = o.mode == DatasetOptions::Mode::Grid
                                   ? ParameterSpace::grid(model)
                                   : ParameterSpace::random(model, o.random_count, o.seed);
  // ceil((size - shard) / shards), without overflow for a size near 2^63
  const int64_t inShard = space.size() > o.shard ? (space.size() - o.shard - 1) / o.shards + 1 : 0;
  const int64_t total = o.limit >= 0 ? std::min(inShard, o.limit) : inShard;
  const int64_t P = model.np();
  const auto nt = static_cast<int64_t>(o.simulator.times.empty() ? model.span().samples : o.simulator.times.size());
  const int64_t width = 2 * static_cast<int64_t>(model.outputs().size());  // x, y of each output point
  const int64_t T2 = nt * width;
  // The job keeps a few bytes per chunk in memory: bound it (10^12 sets are
  // some 10^5 machine-years of simulation; shards cut a larger job).
  constexpr int64_t kMostSets = 1'000'000'000'000;
  if (total > kMostSets)
    throw std::invalid_argument("the job has " + std::to_string(total) + " sets, more than the 10^12 one folder "
                                "holds; cut it with --shard K/M or --limit N");
  const int64_t nchunks = (total + o.chunk - 1) / o.chunk;

  // The job's identity: a folder holds one job, which a rerun resumes.
  const common::Ranks& ranks = o.ranks ? *o.ranks : common::loneProcess();
  const fs::path dir(o.out), chunks = dir / "chunks";
  const auto tolerances = o.simulator.resolved(model);
  const nlohmann::json job{{"model_hash", textHash(model_text)},
                           {"job", o.describe()},
                           {"sets", total},
                           {"rtol", tolerances.rtol},
                           {"atol", tolerances.atol}};
  DatasetSummary sum;
  sum.requested = total;
  sum.chunks = nchunks;
  // Rank 0 claims the folder (the others would race it on the same files)
  // and holds its lock to the end; they wait to hear whether it could, and
  // whether the job is done already.
  std::exception_ptr setUpError;
  std::optional<common::FolderLock> folderLock;
  bool complete = false;
  if (ranks.root()) {
    try {
      folderLock.emplace(dir.string(), "dataset run");
      complete = claimFolder(dir, chunks, job);
    } catch (...) {
      setUpError = std::current_exception();
    }
  }
  if (!ranks.all(!setUpError)) {
    if (setUpError) std::rethrow_exception(setUpError);
    throw common::RankFailure("rank 0 could not take '" + dir.string() + "' for the job (its message says why)");
  }
  if (!ranks.all(!(ranks.root() && complete))) {  // rank 0 found the job complete
    std::ifstream in(dir / "meta.json");
    nlohmann::json meta;
    in >> meta;
    sum.valid = meta["counts"]["valid"];
    sum.singular = meta["counts"]["singular"];
    for (auto& [k, v] : meta["counts"]["singular_by_cause"].items()) sum.causes[k] = v;
    sum.already_complete = true;
    return sum;
  }

  // Which chunks are already done (complete and intact)? Each chunk's counts
  // are kept from here or from the worker that writes it, so that joining
  // reads every chunk only once.
  enum : char { kMissing, kMaking, kDone };  // a chunk's state, as this rank knows it
  std::vector<char> stateOf(static_cast<size_t>(nchunks), kMissing);
  std::vector<int64_t> validOf(static_cast<size_t>(nchunks), 0);
  std::vector<std::map<std::string, int64_t>> causesOf(static_cast<size_t>(nchunks));
  int64_t reusedSets = 0;
  // chunk k as the job wrote it (complete and intact), read into c
  auto readWhole = [&](int64_t k, ChunkFile& c) {
    return decode(chunkPath(chunks, k), P, T2, c) && c.first == k * o.chunk &&  // (false for a missing file)
           c.count == std::min(o.chunk, total - k * o.chunk);
  };
  auto record = [&](int64_t k, const ChunkFile& c) {  // chunk k done, its counts kept
    stateOf[static_cast<size_t>(k)] = kDone;
    validOf[static_cast<size_t>(k)] = c.valid;
    causesOf[static_cast<size_t>(k)] = c.causes;
  };
  auto takeIfDone = [&](int64_t k) {
    ChunkFile c;
    if (!readWhole(k, c)) return false;
    record(k, c);
    reusedSets += c.count;
    return true;
  };
  // This rank's chunks are k = rank, rank + ranks, ... (its list). A chunk
  // whose file is there but not whole is removed, so that once every rank has
  // looked at its list a chunk's file there is whole: a rank that has finished
  // its list helps the others from the ends of theirs, and each rank skips a
  // chunk another has written (a rank's share of the join, or slower chunks,
  // left one rank idle for a tenth of the job).
  const int64_t R = ranks.size();
  auto listSize = [&](int64_t r) { return nchunks > r ? (nchunks - r - 1) / R + 1 : int64_t{0}; };
  const int64_t mine = listSize(ranks.rank());
  for (int64_t i = 0; i < mine; ++i) {
    const int64_t k = ranks.rank() + i * R;
    const bool reused = takeIfDone(k);
    sum.chunks_reused += reused;
    std::error_code gone;
    if (!reused && R > 1) fs::remove(chunkPath(chunks, k), gone);
  }
  if (R > 1) ranks.all(true);  // every rank has looked at its list

  std::atomic<int64_t> nextChunk{0}, setsDone{reusedSets}, setsOfOthers{0}, chunksMade{0};
  // helpStep[d]: how far this rank has gone down the list of rank + d; rank
  // + d's helpers take every (R - 1)-th chunk of it, each from its own offset
  // d, so that two helpers never make the same chunk
  std::vector<std::atomic<int64_t>> helpStep(static_cast<size_t>(R));
  std::atomic<bool> stopping{false};
  std::exception_ptr failure;
  std::mutex mutex;  // guards stateOf, validOf, causesOf and failure while the workers run
  std::condition_variable chunkDone;
  auto worker = [&] {
    try {
      Simulator sim(model, o.simulator);
      SimulationResult r;
      std::vector<double> p(static_cast<size_t>(P));
      auto make = [&](int64_t k) {
        if (R > 1 && fs::exists(chunkPath(chunks, k))) return;  // another rank's (rank 0 joins it from the file)
        {
          std::lock_guard<std::mutex> lock(mutex);
          if (stateOf[static_cast<size_t>(k)] != kMissing) return;
          stateOf[static_cast<size_t>(k)] = kMaking;  // this worker's to make
        }
        Chunk c;
        c.first = k * o.chunk;
        c.count = std::min(o.chunk, total - c.first);
        c.traj.reserve(static_cast<size_t>(c.count * T2));
        for (int64_t j = c.first; j < c.first + c.count; ++j) {
          const int64_t index = space.shuffled(o.shard + j * o.shards);
          space.at(index, p.data());
          sim.run(p, r);
          if (!r.summary.ok()) {
            ++c.causes[singularCategory(r.summary)];
            continue;
          }
          c.index.push_back(index);
          c.params.insert(c.params.end(), p.begin(), p.end());
          for (Eigen::Index t = 0; t < r.points.rows(); ++t)
            for (Eigen::Index q = 0; q < r.points.cols(); ++q) c.traj.push_back(static_cast<float>(r.points(t, q)));
          ++setsDone;
        }
        setsDone += c.count - c.valid();
        // Not synced: a chunk torn by a crash fails its checksum and is
        // computed again (a sync per chunk cost the job some 10 %).
        writeFileAtomically(chunkPath(chunks, k).string(), encode(c, P, T2), false);
        ++chunksMade;
        {
          std::lock_guard<std::mutex> lock(mutex);
          validOf[static_cast<size_t>(k)] = c.valid();
          causesOf[static_cast<size_t>(k)] = c.causes;
          stateOf[static_cast<size_t>(k)] = kDone;
        }
        chunkDone.notify_all();
      };
      for (int64_t i; !stopping && (i = nextChunk++) < mine;) make(ranks.rank() + i * R);
      for (int64_t d = 1; d < R; ++d) {
        const int64_t v = (ranks.rank() + d) % R, size = listSize(v);
        for (int64_t j; !stopping && (j = size - d - helpStep[static_cast<size_t>(d)]++ * (R - 1)) >= 0;) make(v + j * R);
      }
    } catch (...) {
      {
        std::lock_guard<std::mutex> lock(mutex);
        if (!failure) failure = std::current_exception();
      }
      stopping = true;  // the others stop after their chunk
      chunkDone.notify_all();
    }
  };
  // Join the chunks, in order, into the final files while the workers run
  // (joining afterwards took a seventh of the job).
  std::optional<JoinedFile> fp, ft, fi;  // rank 0's
  if (ranks.root()) {
    fp.emplace(dir / "params.npy", common::NpyType::Float64, std::vector<int64_t>{total, P});
    ft.emplace(dir / "trajectories.npy", common::NpyType::Float32, std::vector<int64_t>{total, nt, width});
    fi.emplace(dir / "index.npy", common::NpyType::Int64, std::vector<int64_t>{total});
  }
  // rank 0 shows the job: its own sets as they are made, the others' as it joins them
  common::ProgressBar bar(R == 1 ? "simulating" : "simulating (" + std::to_string(R) + " ranks)", total,
                          o.progress && ranks.root());
  std::vector<std::thread> pool;
  for (int t = 0; t < o.threads; ++t) pool.emplace_back(worker);
  std::atomic<bool> finished{false};
  std::thread reporter([&] {
    while (!finished) {
      bar.update(setsDone + setsOfOthers);
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  });

  // Rank 0 joins chunk after chunk as it is done: the ones its workers make
  // once they say so, the others once their files are there (written
  // atomically, so a file there is whole), until every rank has finished.
  bool ranksFinished = false, stopJoining = false;  // guarded by mutex
  auto awaitChunk = [&](int64_t k, ChunkFile& c) {  // false: stop (a failure)
    std::unique_lock<std::mutex> lock(mutex);
    for (;;) {
      if (failure || stopJoining) return false;
      const char state = stateOf[static_cast<size_t>(k)];
      if (state == kMaking || (R == 1 && state == kMissing && !ranksFinished)) {  // this rank's workers say when
        chunkDone.wait(lock);
        continue;
      }
      const bool last = ranksFinished;
      lock.unlock();
      const bool whole = readWhole(k, c);  // read unlocked, recorded under the lock
      lock.lock();
      if (state == kDone) {
        if (!whole || c.valid != validOf[static_cast<size_t>(k)])
          throw common::FileError("chunk " + chunkPath(chunks, k).string() + " was damaged while the job ran");
        return true;
      }
      if (whole) {
        if (stateOf[static_cast<size_t>(k)] == kMissing) setsOfOthers += c.count;
        record(k, c);
        return true;
      }
      if (last)
        throw common::FileError("chunk " + chunkPath(chunks, k).string() + " is missing or damaged after every rank finished");
      chunkDone.wait_for(lock, std::chrono::milliseconds(20));
    }
  };
  auto joinChunks = [&] {
    for (int64_t k = 0; k < nchunks; ++k) {
      ChunkFile c;
      if (!awaitChunk(k, c)) return;
      sum.valid += c.valid;
      for (const auto& [name, n] : c.causes) sum.causes[name] += n, sum.singular += n;
      const auto v = static_cast<size_t>(c.valid);
      const char* index = c.bytes.data() + c.payload_at;
      const char* params = index + v * 8;
      fp->append(params, v * static_cast<size_t>(P) * 8);
      ft->append(params + v * static_cast<size_t>(P) * 8, v * static_cast<size_t>(T2) * 4);
      fi->append(index, v * 8);
    }
  };
  // the final counts into the headers, then the files into place
  auto commitFiles = [&] {
    fp->commit({sum.valid, P}), ft->commit({sum.valid, nt, width}), fi->commit({sum.valid});
  };
  std::exception_ptr joinFailure;
  std::thread joiner;
  if (ranks.root())
    joiner = std::thread([&] {
      try {
        joinChunks();
      } catch (...) {
        joinFailure = std::current_exception();
        stopping = true;
      }
    });
  for (auto& t : pool) t.join();
  // with other ranks: whether every rank finished its chunks (a collective,
  // on this thread only; the joiner meanwhile takes their files)
  const bool allFinished = R == 1 || ranks.all(!failure);
  {
    std::lock_guard<std::mutex> lock(mutex);
    ranksFinished = true, stopJoining = !allFinished;
  }
  chunkDone.notify_all();
  if (joiner.joinable()) joiner.join();
  finished = true;
  reporter.join();
  if (R > 1) {
    if (!allFinished) {
      if (failure) std::rethrow_exception(failure);
      throw common::RankFailure("another rank failed (its message says why); a rerun resumes from the chunks done");
    }
    if (ranks.root() && !joinFailure) {
      try {
        commitFiles();
      } catch (...) {
        joinFailure = std::current_exception();
      }
    }
    // the others wait for rank 0's files; each rank's counts of chunks made and reused go along
    const int64_t mineToAll[3] = {joinFailure ? 0 : 1, chunksMade, sum.chunks_reused};
    std::vector<int64_t> fromAll(static_cast<size_t>(3 * R));
    ranks.allGather(mineToAll, sizeof mineToAll, fromAll.data());
    sum.chunks_reused = 0;
    for (int64_t r = 0; r < R; ++r) {
      sum.chunks_made.push_back(fromAll[static_cast<size_t>(3 * r + 1)]);
      sum.chunks_reused += fromAll[static_cast<size_t>(3 * r + 2)];
    }
    if (fromAll[0] == 0) {
      if (joinFailure) std::rethrow_exception(joinFailure);
      throw common::RankFailure("rank 0 could not join the chunks (its message says why)");
    }
    if (!ranks.root()) {
      sum.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      return sum;
    }
  }
  if (failure) std::rethrow_exception(failure);
  if (joinFailure) std::rethrow_exception(joinFailure);
  bar.finish(setsDone + setsOfOthers);
  if (R == 1) commitFiles(), sum.chunks_made = {chunksMade};
  sum.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  nlohmann::json meta;
  meta["model"] = {{"file", model_path}, {"fnv1a64", job["model_hash"]}};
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
  meta["checksums"] = {{"params.npy", fp->checksum()}, {"trajectories.npy", ft->checksum()}, {"index.npy", fi->checksum()}};
  meta["tolerances"] = {{"rtol", tolerances.rtol}, {"atol", tolerances.atol}};
  meta["versions"] = {{"mechsynth", "0.1.0"}, {"sundials", multibody::sundialsVersion()}};
  writeFileAtomically((dir / "meta.json").string(), meta.dump(1) + "\n");
  // how this run made it: not the data's description, so apart from meta.json
  const nlohmann::json run{{"threads", o.threads}, {"ranks", R}, {"wall_s", sum.wall_s},
                           {"chunks_reused", sum.chunks_reused}, {"chunks_made_by_rank", sum.chunks_made}};
  writeFileAtomically((dir / "run.json").string(), run.dump(1) + "\n");
  // The final files are in place: the chunks are no longer needed.
  fs::remove(chunks / "incomplete");
  std::error_code ec;
  if (!o.keep_chunks) fs::remove_all(chunks, ec);
  return sum;
}

// ---------------------------------------------------------------------------

DatasetReader::DatasetReader(const std::vector<std::string>& folders, DatasetCheck check) {
  if (folders.empty()) throw std::invalid_argument("no dataset folder given");
  for (size_t a = 0; a < folders.size(); ++a)
    for (size_t b = 0; b < a; ++b) {
      std::error_code ec;
      if (fs::equivalent(folders[a], folders[b], ec))
        throw std::invalid_argument("'" + folders[a] + "' is given twice: its sets would be read twice, and the "
                                    "validation sets would be among the training sets");
    }
  for (const auto& f : folders) {
    const fs::path d(f);
    auto fail = [&](const std::string& why) { throw std::invalid_argument("'" + f + "'" + why); };
    std::ifstream in(d / "meta.json");
    if (!in) fail(" is not a finished dataset (no meta.json)");
    nlohmann::json meta;
    std::vector<std::string> names;
    std::vector<double> lower, upper;
    std::string hash, modelFile;
    int64_t nt = 0, width = 0, valid = 0;
    try {
      in >> meta;
      for (const auto& p : meta.at("parameters")) {
        names.push_back(p.at("name"));
        lower.push_back(p.at("lower")), upper.push_back(p.at("upper"));
      }
      hash = meta.at("model").at("fnv1a64");
      modelFile = meta.at("model").at("file");
      nt = static_cast<int64_t>(meta.at("times").size());
      width = 2 * static_cast<int64_t>(meta.at("outputs").size());
      const auto& counts = meta.at("counts");
      valid = counts.at("valid");
      int64_t singular = 0;
      for (const auto& [cause, n] : counts.at("singular_by_cause").items()) singular += n.get<int64_t>();
      if (valid < 0 || singular != counts.at("singular").get<int64_t>() ||
          counts.at("requested").get<int64_t>() != valid + singular)
        fail("/meta.json: its counts do not add up (requested = valid + singular, singular = the sum of its causes)");
    } catch (const nlohmann::json::exception& e) {
      fail("/meta.json is damaged or not a dataset's: " + std::string(e.what()));
    }
    if (parts_.empty()) {
      names_ = names, lower_ = lower, upper_ = upper;
      model_file_ = modelFile;
      model_hash_ = hash;
    } else if (names != names_) {
      fail(" has other parameters than '" + folders[0] + "'");
    } else if (hash != model_hash_) {
      fail(" was made from another linkage file than '" + folders[0] + "'");
    }
    Part part = [&] {
      try {
        return Part{common::NpyArray((d / "params.npy").string()), common::NpyArray((d / "trajectories.npy").string()),
                    common::NpyArray((d / "index.npy").string()), size_};
      } catch (const std::runtime_error& e) {
        throw std::invalid_argument(e.what());
      }
    }();
    if (part.params.rows() != part.trajectories.rows() || part.params.rows() != part.index.rows() ||
        part.params.type() != common::NpyType::Float64 || part.trajectories.type() != common::NpyType::Float32 ||
        part.index.type() != common::NpyType::Int64)
      fail(": the arrays do not match");
    // The arrays' shapes are what meta.json says: N x P, N x T x (2 outputs), N.
    const auto& ts = part.trajectories.shape();
    if (part.params.shape().size() != 2 || part.params.shape()[1] != static_cast<int64_t>(names.size()))
      fail("/params.npy: not sets x " + std::to_string(names.size()) + " parameters");
    if (ts.size() != 3 || ts[1] != nt || ts[2] != width)
      fail("/trajectories.npy: not sets x " + std::to_string(nt) + " instants x " + std::to_string(width) +
           " coordinates, as meta.json says");
    if (part.index.shape().size() != 1) fail("/index.npy: not one index per set");
    if (part.params.rows() != valid)
      fail(": the arrays hold " + std::to_string(part.params.rows()) + " sets, meta.json counts " +
           std::to_string(valid) + " valid ones");
    // A NaN or infinity would reach the loss as a diverged training: refuse it here, by row.
    const double* pv = part.params.data<double>();
    const float* tv = part.trajectories.data<float>();
    for (int64_t i = 0; i < part.params.rows(); ++i) {
      bool finite = true;
      for (int64_t k = 0; k < part.params.rowSize(); ++k) finite &= std::isfinite(pv[i * part.params.rowSize() + k]);
      for (int64_t k = 0; k < part.trajectories.rowSize(); ++k)
        finite &= std::isfinite(tv[i * part.trajectories.rowSize() + k]);
      if (!finite)
        fail(": row " + std::to_string(i) + " (set " + std::to_string(part.index.data<int64_t>()[i]) +
             ") holds a value that is not finite");
    }
    // The files are the ones the job wrote: sizes always, checksums on a full check.
    if (meta.contains("checksums")) {
      const std::pair<const char*, const common::NpyArray*> files[] = {
          {"params.npy", &part.params}, {"trajectories.npy", &part.trajectories}, {"index.npy", &part.index}};
      for (const auto& [name, array] : files) {
        // data_xxh3: of the bytes after the header, whose fields are checked
        // above (written so since the join hashes as it writes); xxh3: of the
        // whole file (folders written before)
        std::string sum;
        uint64_t bytes = 0;
        bool wholeFile = false;
        try {
          const auto& entry = meta["checksums"].at(name);
          bytes = entry.at("bytes");
          wholeFile = !entry.contains("data_xxh3");
          sum = entry.at(wholeFile ? "xxh3" : "data_xxh3");
          const uint64_t header = wholeFile ? array->headerBytes() : entry.at("header_bytes").get<uint64_t>();
          if (header != array->headerBytes())
            fail("/" + std::string(name) + " has a header of " + std::to_string(array->headerBytes()) +
                 " bytes, meta.json says " + std::to_string(header));
        } catch (const nlohmann::json::exception& e) {
          fail("/meta.json: no checksum of " + std::string(name));
        }
        if (array->file().size() != bytes)
          fail("/" + std::string(name) + " holds " + std::to_string(array->file().size()) + " bytes, meta.json says " +
               std::to_string(bytes));
        if (check == DatasetCheck::Full && common::xxh3Hex(wholeFile ? array->file() : array->payload()) != sum)
          fail("/" + std::string(name) + " does not match its checksum in meta.json (damaged or changed since written)");
      }
    }
    if (parts_.empty()) {
      params_ = static_cast<int>(part.params.rowSize());
      row_ = part.trajectories.rowSize();
      width_ = width;
    } else if (part.params.rowSize() != params_ || part.trajectories.rowSize() != row_) {
      fail(": other array shapes than '" + folders[0] + "'");
    }
    size_ += part.params.rows();
    parts_.push_back(std::move(part));
  }
  // Training and synthesis fit the first output point: of a dataset that
  // stores several, its x, y are gathered once into one compact array.
  traj_ = width_ > 0 ? row_ / width_ * 2 : row_;
  if (width_ > 2) {
    first_output_.resize(static_cast<size_t>(size_ * traj_));
    for (const auto& p : parts_)
      for (int64_t l = 0; l < p.params.rows(); ++l) {
        const float* from = p.trajectories.data<float>() + l * row_;
        float* to = first_output_.data() + (p.first + l) * traj_;
        for (int64_t k = 0; k < traj_ / 2; ++k) to[2 * k] = from[k * width_], to[2 * k + 1] = from[k * width_ + 1];
      }
  }
  // Shards of one job hold disjoint sets; a copy of a shard would repeat them.
  if (parts_.size() > 1) {
    std::vector<int64_t> all;
    all.reserve(static_cast<size_t>(size_));
    for (const auto& p : parts_) all.insert(all.end(), p.index.data<int64_t>(), p.index.data<int64_t>() + p.index.rows());
    std::sort(all.begin(), all.end());
    if (const auto it = std::adjacent_find(all.begin(), all.end()); it != all.end())
      throw std::invalid_argument("set " + std::to_string(*it) + " is in more than one of the folders (a shard given "
                                  "twice, or shards of different jobs?)");
  }
}

const DatasetReader::Part& DatasetReader::part(int64_t i, int64_t& local) const {
  if (i < 0 || i >= size_) throw std::out_of_range("dataset row out of range");
  size_t k = parts_.size() - 1;
  while (parts_[k].first > i) --k;
  local = i - parts_[k].first;
  return parts_[k];
}

const double* DatasetReader::params(int64_t i) const {
  int64_t l = 0;
  const Part& p = part(i, l);
  return p.params.data<double>() + l * params_;
}

const float* DatasetReader::trajectory(int64_t i) const {
  if (!first_output_.empty()) {
    if (i < 0 || i >= size_) throw std::out_of_range("dataset row out of range");
    return first_output_.data() + i * traj_;
  }
  int64_t l = 0;
  const Part& p = part(i, l);
  return p.trajectories.data<float>() + l * traj_;
}

int64_t DatasetReader::index(int64_t i) const {
  int64_t l = 0;
  const Part& p = part(i, l);
  return p.index.data<int64_t>()[l];
}

}  // namespace mechsynth::synth

namespace mechsynth::synth {
std::string textHash(const std::string& text) { return hex(fnv1a(text.data(), text.size())); }
}  // namespace mechsynth::synth
