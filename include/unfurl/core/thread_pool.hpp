// A fixed pool of worker threads: the daemon's solver pool (2 threads on the robot PC) and the
// batch runner of the table tools.
//
// Contract: tasks run in FIFO order on any worker; submit() is thread-safe. A task must not
// wait on another task of the same pool (with two workers that deadlocks). The destructor
// finishes queued tasks and joins. parallel_for() is deterministic as long as iteration i only
// writes outputs that belong to i.
//
// Example usage:
//   ThreadPool pool(2);
//   std::vector<double> out(n);
//   pool.parallel_for(n, [&](size_t i, size_t worker) { out[i] = simulate(i, worker); });
#pragma once

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
#include <future>
#include <mutex>
#include <thread>
#include <vector>

namespace unfurl {

class ThreadPool {
 public:
  explicit ThreadPool(size_t threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  size_t size() const { return workers_.size(); }

  // Runs task(worker_index) on a worker; the future carries its completion.
  std::future<void> submit(std::function<void(size_t worker)> task);

  // Runs body(i, worker) for i in [0, n), dynamically balanced, and waits for all of them.
  // `worker` (< size()) lets a body use per-worker scratch state (e.g. one solver each).
  void parallel_for(size_t n, const std::function<void(size_t i, size_t worker)>& body);

 private:
  void run(size_t worker);

  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<std::packaged_task<void(size_t)>> queue_;
  bool stopping_ = false;
  std::vector<std::thread> workers_;
};

}  // namespace unfurl
