// The benchmark's stand-in for an engine's job system (bench_crowd): a fixed
// pool of threads, the caller one of them, running parallel_for batches. Not
// part of the runtime, which starts no threads: an engine has its own.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace shellik::bench {

class CrowdJobs {
 public:
  // `threads` in all: the caller and threads - 1 workers.
  explicit CrowdJobs(int threads) {
    for (int t = 1; t < threads; ++t) workers_.emplace_back([this] { work(); });
  }
  ~CrowdJobs() {
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    wake_.notify_all();
    for (std::thread& t : workers_) t.join();
  }
  CrowdJobs(const CrowdJobs&) = delete;
  CrowdJobs& operator=(const CrowdJobs&) = delete;

  int thread_count() const { return static_cast<int>(workers_.size()) + 1; }

  // f(i) for i in [0, count), claimed one at a time by whichever thread is
  // free (characters cost about the same; one at a time balances the tail).
  // Returns when every f(i) has returned.
  void parallel_for(std::size_t count, const std::function<void(std::size_t)>& f) {
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      task_ = &f;
      count_ = count;
      next_.store(0, std::memory_order_relaxed);
      busy_ = workers_.size();
      ++generation_;
    }
    wake_.notify_all();
    run_items();
    std::unique_lock<std::mutex> lock(mutex_);
    done_.wait(lock, [&] { return busy_ == 0; });
    task_ = nullptr;
  }

 private:
  void run_items() {
    for (std::size_t i = next_.fetch_add(1, std::memory_order_relaxed); i < count_;
         i = next_.fetch_add(1, std::memory_order_relaxed))
      (*task_)(i);
  }
  void work() {
    std::size_t seen = 0;
    for (;;) {
      {
        std::unique_lock<std::mutex> lock(mutex_);
        wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
        if (stop_) return;
        seen = generation_;
      }
      run_items();
      {
        const std::lock_guard<std::mutex> lock(mutex_);
        --busy_;
      }
      done_.notify_one();
    }
  }

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  const std::function<void(std::size_t)>* task_ = nullptr;
  std::size_t count_ = 0, busy_ = 0, generation_ = 0;
  std::atomic<std::size_t> next_{0};
  bool stop_ = false;
};

}  // namespace shellik::bench
