// The daemon's solver pool: a ThreadPool whose workers run at a lower CPU priority (nice +N),
// so that simulation batches never delay the control socket or the run thread on the robot PC's
// two cores (bench/control_bench measures `status` latency with the pool saturated).
#pragma once

#include <cstddef>
#include <memory>

#include <future>

#include "unfurl/core/thread_pool.hpp"
#include "unfurl/daemon/systemd_notify.hpp"

namespace unfurl::daemon {

// Linux nice values are per thread and inherited by threads a thread creates, so the pool is
// built on a helper thread that first lowers its own priority; the caller's stays as it was.
// A failure to lower it (it cannot fail upward without privileges) leaves the default priority.
std::unique_ptr<ThreadPool> make_solver_pool(size_t threads, int nice_increment = 5);

// The solver pool's watchdog check-in: post() (from the supervisor's tick) submits one probe task
// at a time, which checks `beat` in when a worker runs it. While the pool is busy the probe waits
// in the FIFO queue, so a batch longer than the heartbeat's limit, or a hung task, trips the
// watchdog; choose the limit above the longest batch (unfurld.yaml: timeouts_ms.solver_silence).
class PoolProbe {
 public:
  PoolProbe(ThreadPool& pool, Heartbeat& beat) : pool_(pool), beat_(beat) {}
  ~PoolProbe();  // waits for a probe in flight
  PoolProbe(const PoolProbe&) = delete;
  PoolProbe& operator=(const PoolProbe&) = delete;
  void post();

 private:
  ThreadPool& pool_;
  Heartbeat& beat_;
  std::future<void> in_flight_;
};

}  // namespace unfurl::daemon
