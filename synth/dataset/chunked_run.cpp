// How the ranks share a job: rank r's chunks are k = r, r + R, ... (its
// list). A chunk whose file is there but not whole is removed first, so that
// once every rank has looked at its list a chunk's file there is whole: a
// rank that has finished its list helps the others from the ends of theirs,
// and each rank skips a chunk another has written, so that no rank idles
// while another has a share of the join or slower chunks. Rank 0 joins the
// chunks in order as they are done, its own once its workers say so, the
// others' once their files are there (written atomically, so a file there
// is whole): the join runs beside the simulation, not after it.
#include "mechsynth/synth/dataset/chunked_run.hpp"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "mechsynth/common/atomic_file.hpp"
#include "mechsynth/common/errors.hpp"
#include "mechsynth/common/progress.hpp"
#include "mechsynth/multibody/integrator/simulator.hpp"
#include "mechsynth/synth/dataset/chunk_file.hpp"

namespace mechsynth::synth {

namespace fs = std::filesystem;

namespace {

class ChunkedRun {
 public:
  ChunkedRun(const ChunkedJob& job, DatasetSummary& sum)
      : job_(job), o_(job.options), sum_(sum), R_(job.ranks.size()), T2_(job.nt * job.width),
        stateOf_(static_cast<size_t>(job.nchunks), kMissing), validOf_(static_cast<size_t>(job.nchunks), 0),
        causesOf_(static_cast<size_t>(job.nchunks)), helpStep_(static_cast<size_t>(R_)) {}

  std::optional<std::array<JoinedChecksum, 3>> run();

 private:
  enum : char { kMissing, kMaking, kDone };  // a chunk's state, as this rank knows it

  int64_t listSize(int64_t r) const { return job_.nchunks > r ? (job_.nchunks - r - 1) / R_ + 1 : int64_t{0}; }
  // chunk k as the job wrote it (complete and intact), read into c
  bool readWhole(int64_t k, ChunkFile& c) const {
    return decodeChunk(chunkPath(job_.chunks, k), job_.P, T2_, c) &&  // (false for a missing file)
           c.first == k * o_.chunk && c.count == std::min(o_.chunk, job_.total - k * o_.chunk);
  }
  void record(int64_t k, const ChunkFile& c) {  // chunk k done, its counts kept
    stateOf_[static_cast<size_t>(k)] = kDone;
    validOf_[static_cast<size_t>(k)] = c.valid;
    causesOf_[static_cast<size_t>(k)] = c.causes;
  }
  void reuseOwnChunks();
  void worker();
  void makeChunk(multibody::Simulator& sim, multibody::SimulationResult& r, std::vector<double>& p, int64_t k);
  bool awaitChunk(int64_t k, ChunkFile& c);
  void joinChunks();
  void commitFiles() {
    fp_->commit({sum_.valid, job_.P}), ft_->commit({sum_.valid, job_.nt, job_.width}), fi_->commit({sum_.valid});
  }
  void shareCounts(std::exception_ptr& joinFailure);

  const ChunkedJob& job_;
  const DatasetOptions& o_;
  DatasetSummary& sum_;
  const int64_t R_, T2_;
  // Each chunk's counts are kept from the scan or from the worker that
  // writes it, so that joining reads every chunk only once.
  std::vector<char> stateOf_;
  std::vector<int64_t> validOf_;
  std::vector<std::map<std::string, int64_t>> causesOf_;
  int64_t mine_ = 0;
  std::atomic<int64_t> nextChunk_{0}, setsDone_{0}, setsOfOthers_{0}, chunksMade_{0};
  // helpStep_[d]: how far this rank has gone down the list of rank + d; rank
  // + d's helpers take every (R - 1)-th chunk of it, each from its own offset
  // d, so that two helpers never make the same chunk
  std::vector<std::atomic<int64_t>> helpStep_;
  std::atomic<bool> stopping_{false};
  std::exception_ptr failure_;
  std::mutex mutex_;  // guards stateOf_, validOf_, causesOf_, failure_ and the two below while the workers run
  std::condition_variable chunkDone_;
  bool ranksFinished_ = false, stopJoining_ = false;
  std::optional<JoinedFile> fp_, ft_, fi_;  // rank 0's
};

// This rank's list: a chunk done is reused, one not whole removed (with other ranks).
void ChunkedRun::reuseOwnChunks() {
  int64_t reusedSets = 0;
  mine_ = listSize(job_.ranks.rank());
  for (int64_t i = 0; i < mine_; ++i) {
    const int64_t k = job_.ranks.rank() + i * R_;
    ChunkFile c;
    const bool reused = readWhole(k, c);
    if (reused) record(k, c), reusedSets += c.count;
    sum_.chunks_reused += reused;
    std::error_code gone;
    if (!reused && R_ > 1) fs::remove(chunkPath(job_.chunks, k), gone);
  }
  setsDone_ = reusedSets;
  if (R_ > 1) job_.ranks.all(true);  // every rank has looked at its list
}

void ChunkedRun::makeChunk(multibody::Simulator& sim, multibody::SimulationResult& r, std::vector<double>& p,
                           int64_t k) {
  if (R_ > 1 && fs::exists(chunkPath(job_.chunks, k))) return;  // another rank's (rank 0 joins it from the file)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (stateOf_[static_cast<size_t>(k)] != kMissing) return;
    stateOf_[static_cast<size_t>(k)] = kMaking;  // this worker's to make
  }
  Chunk c;
  c.first = k * o_.chunk;
  c.count = std::min(o_.chunk, job_.total - c.first);
  c.traj.reserve(static_cast<size_t>(c.count * T2_));
  for (int64_t j = c.first; j < c.first + c.count; ++j) {
    const int64_t index = job_.space.shuffled(o_.shard + j * o_.shards);
    job_.space.at(index, p.data());
    sim.run(p, r);
    if (!r.summary.ok()) {
      ++c.causes[singularCategory(r.summary)];
      continue;
    }
    c.index.push_back(index);
    c.params.insert(c.params.end(), p.begin(), p.end());
    for (Eigen::Index t = 0; t < r.points.rows(); ++t)
      for (Eigen::Index q = 0; q < r.points.cols(); ++q) c.traj.push_back(static_cast<float>(r.points(t, q)));
    ++setsDone_;
  }
  setsDone_ += c.count - c.valid();
  // Not synced: a chunk torn by a crash fails its checksum and is computed
  // again, cheaper than a sync per chunk.
  common::writeFileAtomically(chunkPath(job_.chunks, k).string(), encodeChunk(c, job_.P, T2_), false);
  ++chunksMade_;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    validOf_[static_cast<size_t>(k)] = c.valid();
    causesOf_[static_cast<size_t>(k)] = c.causes;
    stateOf_[static_cast<size_t>(k)] = kDone;
  }
  chunkDone_.notify_all();
}

// This rank's chunks, then the others' from the ends of their lists.
void ChunkedRun::worker() {
  try {
    multibody::Simulator sim(job_.model, o_.simulator);
    multibody::SimulationResult r;
    std::vector<double> p(static_cast<size_t>(job_.P));
    const int64_t rank = job_.ranks.rank();
    for (int64_t i; !stopping_ && (i = nextChunk_++) < mine_;) makeChunk(sim, r, p, rank + i * R_);
    for (int64_t d = 1; d < R_; ++d) {
      const int64_t v = (rank + d) % R_, size = listSize(v);
      for (int64_t j; !stopping_ && (j = size - d - helpStep_[static_cast<size_t>(d)]++ * (R_ - 1)) >= 0;)
        makeChunk(sim, r, p, v + j * R_);
    }
  } catch (...) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!failure_) failure_ = std::current_exception();
    }
    stopping_ = true;  // the others stop after their chunk
    chunkDone_.notify_all();
  }
}

// Chunk k for the join, once it is done; false: stop (a failure).
bool ChunkedRun::awaitChunk(int64_t k, ChunkFile& c) {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    if (failure_ || stopJoining_) return false;
    const char state = stateOf_[static_cast<size_t>(k)];
    if (state == kMaking || (R_ == 1 && state == kMissing && !ranksFinished_)) {  // this rank's workers say when
      chunkDone_.wait(lock);
      continue;
    }
    const bool last = ranksFinished_;
    lock.unlock();
    const bool whole = readWhole(k, c);  // read unlocked, recorded under the lock
    lock.lock();
    if (state == kDone) {
      if (!whole || c.valid != validOf_[static_cast<size_t>(k)])
        throw common::FileError("chunk " + chunkPath(job_.chunks, k).string() + " was damaged while the job ran");
      return true;
    }
    if (whole) {
      if (stateOf_[static_cast<size_t>(k)] == kMissing) setsOfOthers_ += c.count;
      record(k, c);
      return true;
    }
    if (last)
      throw common::FileError("chunk " + chunkPath(job_.chunks, k).string() +
                              " is missing or damaged after every rank finished");
    chunkDone_.wait_for(lock, std::chrono::milliseconds(20));
  }
}

void ChunkedRun::joinChunks() {
  for (int64_t k = 0; k < job_.nchunks; ++k) {
    ChunkFile c;
    if (!awaitChunk(k, c)) return;
    sum_.valid += c.valid;
    for (const auto& [name, n] : c.causes) sum_.causes[name] += n, sum_.singular += n;
    const auto v = static_cast<size_t>(c.valid);
    const char* index = c.bytes.data() + c.payload_at;
    const char* params = index + v * 8;
    fp_->append(params, v * static_cast<size_t>(job_.P) * 8);
    ft_->append(params + v * static_cast<size_t>(job_.P) * 8, v * static_cast<size_t>(T2_) * 4);
    fi_->append(index, v * 8);
  }
}

// With other ranks, once all finished: rank 0 commits the files, and the
// others wait for them; each rank's counts of chunks made and reused go along.
void ChunkedRun::shareCounts(std::exception_ptr& joinFailure) {
  if (job_.ranks.root() && !joinFailure) {
    try {
      commitFiles();
    } catch (...) {
      joinFailure = std::current_exception();
    }
  }
  const int64_t mineToAll[3] = {joinFailure ? 0 : 1, chunksMade_, sum_.chunks_reused};
  std::vector<int64_t> fromAll(static_cast<size_t>(3 * R_));
  job_.ranks.allGather(mineToAll, sizeof mineToAll, fromAll.data());
  sum_.chunks_reused = 0;
  for (int64_t r = 0; r < R_; ++r) {
    sum_.chunks_made.push_back(fromAll[static_cast<size_t>(3 * r + 1)]);
    sum_.chunks_reused += fromAll[static_cast<size_t>(3 * r + 2)];
  }
  if (fromAll[0] == 0) {
    if (joinFailure) std::rethrow_exception(joinFailure);
    throw common::RankFailure("rank 0 could not join the chunks (its message says why)");
  }
}

std::optional<std::array<JoinedChecksum, 3>> ChunkedRun::run() {
  reuseOwnChunks();
  const common::Ranks& ranks = job_.ranks;
  if (ranks.root()) {
    fp_.emplace(job_.dir / "params.npy", common::NpyType::Float64, std::vector<int64_t>{job_.total, job_.P});
    ft_.emplace(job_.dir / "trajectories.npy", common::NpyType::Float32,
                std::vector<int64_t>{job_.total, job_.nt, job_.width});
    fi_.emplace(job_.dir / "index.npy", common::NpyType::Int64, std::vector<int64_t>{job_.total});
  }
  // rank 0 shows the job: its own sets as they are made, the others' as it joins them
  common::ProgressBar bar(R_ == 1 ? "simulating" : "simulating (" + std::to_string(R_) + " ranks)", job_.total,
                          o_.progress && ranks.root());
  std::vector<std::thread> pool;
  for (int t = 0; t < o_.threads; ++t) pool.emplace_back([this] { worker(); });
  std::atomic<bool> finished{false};
  std::thread reporter([&] {
    while (!finished) {
      bar.update(setsDone_ + setsOfOthers_);
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  });
  std::exception_ptr joinFailure;
  std::thread joiner;
  if (ranks.root())
    joiner = std::thread([&] {
      try {
        joinChunks();
      } catch (...) {
        joinFailure = std::current_exception();
        stopping_ = true;
      }
    });
  for (auto& t : pool) t.join();
  // with other ranks: whether every rank finished its chunks (a collective,
  // on this thread only; the joiner meanwhile takes their files)
  const bool allFinished = R_ == 1 || ranks.all(!failure_);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ranksFinished_ = true, stopJoining_ = !allFinished;
  }
  chunkDone_.notify_all();
  if (joiner.joinable()) joiner.join();
  finished = true;
  reporter.join();
  if (R_ > 1) {
    if (!allFinished) {
      if (failure_) std::rethrow_exception(failure_);
      throw common::RankFailure("another rank failed (its message says why); a rerun resumes from the chunks done");
    }
    shareCounts(joinFailure);
    if (!ranks.root()) return std::nullopt;
  }
  if (failure_) std::rethrow_exception(failure_);
  if (joinFailure) std::rethrow_exception(joinFailure);
  bar.finish(setsDone_ + setsOfOthers_);
  if (R_ == 1) commitFiles(), sum_.chunks_made = {chunksMade_};
  return std::array<JoinedChecksum, 3>{fp_->checksum(), ft_->checksum(), fi_->checksum()};
}

}  // namespace

std::optional<std::array<JoinedChecksum, 3>> runChunks(const ChunkedJob& job, DatasetSummary& sum) {
  return ChunkedRun(job, sum).run();
}

}  // namespace mechsynth::synth
