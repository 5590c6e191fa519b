// A fixed set of threads that run one job each per call: worker k always
// runs part k, so per-thread state (a simulator, a workspace) stays with its
// part and results do not depend on scheduling. The caller is worker 0.
// (job_runner.hpp builds the sharing of a job's items on it.)
#pragma once

#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace mechsynth::common {

class WorkerPool {
 public:
  explicit WorkerPool(int threads) : n_(threads < 1 ? 1 : threads) {
    for (int k = 1; k < n_; ++k) threads_.emplace_back([this, k] { loop(k); });
  }
  ~WorkerPool() {
    {
      std::lock_guard<std::mutex> l(m_);
      stop_ = true;
    }
    start_.notify_all();
    for (auto& t : threads_) t.join();
  }
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  int size() const { return n_; }
  /// Runs job(k) on worker k for k < size() and waits; rethrows the first exception.
  void run(const std::function<void(int)>& job) {
    {
      std::lock_guard<std::mutex> l(m_);
      job_ = &job;
      pending_ = n_ - 1;
      error_ = nullptr;
      ++generation_;
    }
    start_.notify_all();
    work(0);
    std::unique_lock<std::mutex> l(m_);
    done_.wait(l, [this] { return pending_ == 0; });
    job_ = nullptr;
    if (error_) std::rethrow_exception(error_);
  }

 private:
  void work(int k) {
    try {
      (*job_)(k);
    } catch (...) {
      std::lock_guard<std::mutex> l(m_);
      if (!error_) error_ = std::current_exception();
    }
  }
  void loop(int k) {
    long seen = 0;
    for (;;) {
      {
        std::unique_lock<std::mutex> l(m_);
        start_.wait(l, [&] { return stop_ || generation_ != seen; });
        if (stop_) return;
        seen = generation_;
      }
      work(k);
      std::lock_guard<std::mutex> l(m_);
      if (--pending_ == 0) done_.notify_one();
    }
  }
  int n_;
  std::vector<std::thread> threads_;
  std::mutex m_;
  std::condition_variable start_, done_;
  const std::function<void(int)>* job_ = nullptr;
  int pending_ = 0;
  long generation_ = 0;
  bool stop_ = false;
  std::exception_ptr error_;
};

}  // namespace mechsynth::common
