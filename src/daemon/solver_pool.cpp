#include "unfurl/daemon/solver_pool.hpp"

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <thread>

#include "unfurl/core/log.hpp"
#include "unfurl/core/strings.hpp"

namespace unfurl::daemon {

std::unique_ptr<ThreadPool> make_solver_pool(size_t threads, int nice_increment) {
  std::unique_ptr<ThreadPool> pool;
  std::thread builder([&] {
    const auto tid = static_cast<id_t>(::syscall(SYS_gettid));
    errno = 0;
    const int current = ::getpriority(PRIO_PROCESS, tid);
    if (errno == 0 && ::setpriority(PRIO_PROCESS, tid, current + nice_increment) != 0) {
      log::warning(cat("solver pool: could not lower its priority (nice +", nice_increment, ")"));
    }
    pool = std::make_unique<ThreadPool>(threads);
  });
  builder.join();
  return pool;
}

PoolProbe::~PoolProbe() {
  if (in_flight_.valid()) in_flight_.wait();
}

void PoolProbe::post() {
  if (in_flight_.valid() &&
      in_flight_.wait_for(std::chrono::seconds(0)) != std::future_status::ready) {
    return;
  }
  in_flight_ = pool_.submit([this](size_t) { beat_.check_in(); });
}

}  // namespace unfurl::daemon
