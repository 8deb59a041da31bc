// The daemon's solver pool: a ThreadPool whose workers run at a lower CPU priority (nice +N),
// so that simulation batches never delay the control socket or the run thread on the robot PC's
// two cores (bench/control_bench measures `status` latency with the pool saturated).
#pragma once

#include <cstddef>
#include <memory>

#include "unfurl/core/thread_pool.hpp"

namespace unfurl::daemon {

// Linux nice values are per thread and inherited by threads a thread creates, so the pool is
// built on a helper thread that first lowers its own priority; the caller's stays as it was.
// A failure to lower it (it cannot fail upward without privileges) leaves the default priority.
std::unique_ptr<ThreadPool> make_solver_pool(size_t threads, int nice_increment = 5);

}  // namespace unfurl::daemon
