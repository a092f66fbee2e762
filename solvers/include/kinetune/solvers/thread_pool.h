#pragma once
// A small fixed thread pool for evaluating a population in parallel.

#include <condition_variable>
#include <cstdint>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace kinetune::solvers {

/// Runs fn(i) for i in [0, n) on `num_threads` threads (the caller is one of them).
/// Indices are handed out dynamically, so the order of calls varies, but each call writes its
/// own slot: the result of a ParallelFor is independent of scheduling. The first exception
/// thrown by fn is rethrown in the caller after every index has finished.
class ThreadPool {
 public:
  explicit ThreadPool(int num_threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int num_threads() const { return static_cast<int>(workers_.size()) + 1; }
  void ParallelFor(int n, const std::function<void(int)>& fn);

 private:
  void WorkerLoop();
  void RunChunk();

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable work_ready_;
  std::condition_variable work_done_;
  const std::function<void(int)>* job_ = nullptr;
  int job_size_ = 0;
  int next_index_ = 0;
  int active_workers_ = 0;
  std::uint64_t generation_ = 0;
  bool shutting_down_ = false;
  std::exception_ptr error_;
};

}  // namespace kinetune::solvers
