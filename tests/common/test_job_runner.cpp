#include <doctest/doctest.h>

#include <atomic>
#include <cmath>
#include <stdexcept>
#include <thread>
#include <vector>

#include "mechsynth/common/job_runner.hpp"

using namespace mechsynth;

namespace {

// Rank `rank` of `size`, whose collectives see only this process: what it
// answers for the others is what the test says they would.
struct PretendRanks : common::Ranks {
  int r, n;
  bool others_ok;
  PretendRanks(int rank, int size, bool ok) : r(rank), n(size), others_ok(ok) {}
  int rank() const override { return r; }
  int size() const override { return n; }
  bool all(bool mine) const override { return mine && others_ok; }
};

}  // namespace

TEST_CASE("job runner: each item of this rank once, on any number of threads") {
  for (int threads : {1, 2, 5}) {
    for (int size : {1, 3}) {
      for (int rank = 0; rank < size; ++rank) {
        const PretendRanks ranks(rank, size, true);
        const int64_t items = 101;
        std::vector<std::atomic<int>> hits(items);
        std::atomic<int> workers{0};
        const int64_t mine = common::runJob(items, {&ranks, threads, nullptr}, [&] {
          ++workers;
          return [&](int64_t i) { ++hits[static_cast<size_t>(i)]; };
        });
        CHECK(workers == threads);  // one worker state per thread
        int64_t count = 0;
        for (int64_t i = 0; i < items; ++i) {
          const int expected = i % size == rank ? 1 : 0;
          CHECK(hits[static_cast<size_t>(i)] == expected);
          count += expected;
        }
        CHECK(mine == count);
        CHECK(mine == common::itemsOfRank(items, rank, size));
      }
    }
  }
  CHECK(common::itemsOfRank(2, 3, 4) == 0);  // more ranks than items
}

TEST_CASE("job runner: the first failure stops the rank and reaches the caller, and another rank's too") {
  std::atomic<int> done{0};
  auto failAt = [&](int64_t bad) {
    return [&, bad] {
      return [&, bad](int64_t i) {
        if (i == bad) throw std::runtime_error("item " + std::to_string(i) + " failed");
        ++done;
      };
    };
  };
  // alone, on two threads: item 3 fails; the rest stop soon after, and its message arrives
  CHECK_THROWS_WITH_AS(common::runJob(1000, {nullptr, 2, nullptr}, failAt(3)), "item 3 failed", std::runtime_error);
  CHECK(done < 1000);
  // rank 1 of 2 whose items all succeed, while another rank failed: it is told so
  const PretendRanks healthy(1, 2, false);
  CHECK_THROWS_AS(common::runJob(10, {&healthy, 2, nullptr}, failAt(-1)), common::RankFailure);
  // the failing rank rethrows its own error, not the agreement's
  const PretendRanks failing(0, 2, false);
  CHECK_THROWS_WITH_AS(common::runJob(10, {&failing, 1, nullptr}, failAt(4)), "item 4 failed", std::runtime_error);
}
