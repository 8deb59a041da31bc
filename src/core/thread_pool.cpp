#include "unfurl/core/thread_pool.hpp"

#include <atomic>
#include <stdexcept>

namespace unfurl {

ThreadPool::ThreadPool(size_t threads) {
  if (threads == 0) throw std::invalid_argument("ThreadPool needs at least one thread");
  workers_.reserve(threads);
  for (size_t i = 0; i < threads; ++i) workers_.emplace_back([this, i] { run(i); });
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  for (auto& worker : workers_) worker.join();
}

std::future<void> ThreadPool::submit(std::function<void(size_t)> task) {
  std::packaged_task<void(size_t)> packaged(std::move(task));
  auto future = packaged.get_future();
  {
    std::lock_guard lock(mutex_);
    queue_.push_back(std::move(packaged));
  }
  wake_.notify_one();
  return future;
}

void ThreadPool::parallel_for(size_t n, const std::function<void(size_t, size_t)>& body) {
  std::atomic<size_t> next{0};
  std::vector<std::future<void>> done;
  const size_t tasks = std::min(n, workers_.size());
  done.reserve(tasks);
  for (size_t t = 0; t < tasks; ++t) {
    done.push_back(submit([&](size_t worker) {
      for (size_t i = next++; i < n; i = next++) body(i, worker);
    }));
  }
  for (auto& future : done) future.get();  // rethrows a task's exception (a programmer error)
}

void ThreadPool::run(size_t worker) {
  while (true) {
    std::packaged_task<void(size_t)> task;
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [this] { return stopping_ || !queue_.empty(); });
      if (queue_.empty()) return;  // stopping and drained
      task = std::move(queue_.front());
      queue_.pop_front();
    }
    task(worker);
  }
}

}  // namespace unfurl
