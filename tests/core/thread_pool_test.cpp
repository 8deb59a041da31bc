#include "unfurl/core/thread_pool.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <numeric>
#include <set>

namespace unfurl {
namespace {

TEST(ThreadPool, ParallelForVisitsEveryIndexOnce) {
  ThreadPool pool(2);
  std::vector<std::atomic<int>> visits(1000);
  pool.parallel_for(visits.size(), [&](size_t i, size_t) { ++visits[i]; });
  for (auto& v : visits) EXPECT_EQ(v.load(), 1);
}

TEST(ThreadPool, WorkerIndexIsBelowSize) {
  ThreadPool pool(2);
  std::vector<size_t> worker_of(200);
  pool.parallel_for(worker_of.size(), [&](size_t i, size_t worker) { worker_of[i] = worker; });
  for (size_t w : worker_of) EXPECT_LT(w, pool.size());
}

TEST(ThreadPool, SubmitRunsTasksAndPropagatesExceptions) {
  ThreadPool pool(2);
  std::atomic<int> sum{0};
  std::vector<std::future<void>> futures;
  for (int i = 1; i <= 10; ++i) futures.push_back(pool.submit([&, i](size_t) { sum += i; }));
  for (auto& f : futures) f.get();
  EXPECT_EQ(sum.load(), 55);
  auto failing = pool.submit([](size_t) { throw std::runtime_error("boom"); });
  EXPECT_THROW(failing.get(), std::runtime_error);
}

TEST(ThreadPool, EmptyRangeReturnsImmediately) {
  ThreadPool pool(1);
  int calls = 0;
  pool.parallel_for(0, [&](size_t, size_t) { ++calls; });
  EXPECT_EQ(calls, 0);
}

}  // namespace
}  // namespace unfurl
