#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <thread>

#include "unfurl/daemon/solver_pool.hpp"
#include "unfurl/daemon/systemd_notify.hpp"

namespace unfurl::daemon {
namespace {

int64_t hw_now() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

template <class Predicate>
bool wait_for(Predicate done) {
  for (int k = 0; k < 2000 && !done(); ++k) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return done();
}

TEST(ThreadSupervisor, KeepAliveOnlyWhileEveryThreadChecksIn) {
  int64_t now_ns = 0;
  int sent = 0;
  ThreadSupervisor supervisor([&] { ++sent; }, [&] { return now_ns; });
  Heartbeat& server = supervisor.enroll("control server", 1000);
  Heartbeat& solver = supervisor.enroll("solver 0", 1200);
  EXPECT_TRUE(supervisor.tick());
  now_ns = 900'000'000;
  server.check_in(now_ns);
  EXPECT_TRUE(supervisor.tick());
  // The solver hangs: past its 1.2 s the keep-alive stops, while the server still checks in.
  for (int k = 1; k <= 10; ++k) {
    now_ns = 900'000'000 + k * 500'000'000LL;
    server.check_in(now_ns);
    solver.check_in(k <= 6 ? now_ns : solver.last_ns());
    supervisor.tick();
  }
  EXPECT_EQ(sent, 2 + 8);
  auto alive = supervisor.all_alive();
  ASSERT_FALSE(alive);
  EXPECT_NE(alive.error().message.find("solver 0 silent"), std::string::npos);
  EXPECT_EQ(alive.error().message.find("control server"), std::string::npos);
  solver.check_in(now_ns);
  EXPECT_TRUE(supervisor.tick());
}

TEST(ThreadSupervisor, AWatchedCounterThatStopsMovingTripsIt) {
  int64_t now_ns = 0;
  uint64_t frames = 0;
  ThreadSupervisor supervisor(nullptr, [&] { return now_ns; });
  supervisor.watch_counter("camera", 1000, [&] { return frames; });
  for (int k = 1; k <= 4; ++k) {
    now_ns = k * 400'000'000LL;
    ++frames;
    EXPECT_TRUE(supervisor.tick()) << k;
  }
  for (int k = 5; k <= 7; ++k) {
    now_ns = k * 400'000'000LL;
    supervisor.tick();
  }
  auto alive = supervisor.all_alive();
  ASSERT_FALSE(alive);
  EXPECT_NE(alive.error().message.find("camera silent for 1200 ms"), std::string::npos)
      << alive.error().message;
}

TEST(PoolProbe, AHungSolverTaskStopsTheKeepAlive) {
  int64_t now_ns = 0;
  int sent = 0;
  ThreadPool pool(1);
  ThreadSupervisor supervisor([&] { ++sent; }, [&] { return now_ns; });
  Heartbeat& beat = supervisor.enroll("solver pool", 1000);
  PoolProbe probe(pool, beat);
  supervisor.set_before_tick([&] { probe.post(); });
  // The probe runs: the pool checks in (at the real clock, so use it from here on).
  now_ns = hw_now();
  supervisor.tick();
  ASSERT_TRUE(wait_for([&] { return beat.last_ns() > 0; }));
  // A task that hangs: the next probes queue behind it and nothing checks in any more.
  std::atomic<bool> release{false};
  auto hung = pool.submit([&](size_t) {
    while (!release) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  });
  const int64_t hung_at = hw_now();
  for (int k = 1; k <= 4; ++k) {
    now_ns = hung_at + k * 500'000'000LL;
    supervisor.tick();
  }
  auto alive = supervisor.all_alive();
  ASSERT_FALSE(alive);
  EXPECT_NE(alive.error().message.find("solver pool silent"), std::string::npos);
  release = true;
  hung.wait();
  ASSERT_TRUE(wait_for([&] { return beat.last_ns() > hung_at; }));
  now_ns = hw_now();
  EXPECT_TRUE(supervisor.tick()) << "the probe queued behind the hung task checks in once freed";
}

TEST(SystemdNotifier, SendsDatagramsToNotifySocket) {
  char pattern[] = "/tmp/unfurl-notify-XXXXXX";
  ASSERT_TRUE(mkdtemp(pattern));
  const std::string path = std::string(pattern) + "/notify";
  int fd = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  std::strcpy(address.sun_path, path.c_str());
  ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof address), 0);
  ::setenv("NOTIFY_SOCKET", path.c_str(), 1);
  ::setenv("WATCHDOG_USEC", "3000000", 1);
  ::unsetenv("WATCHDOG_PID");
  SystemdNotifier notifier;
  EXPECT_TRUE(notifier.enabled());
  EXPECT_EQ(notifier.watchdog_interval_ms(), 1500);
  notifier.ready();
  notifier.status("run-000001: PickUp\n(2 s)");
  notifier.watchdog();
  std::vector<std::string> got;
  for (int k = 0; k < 3; ++k) {
    char buffer[512];
    const ssize_t n = ::recv(fd, buffer, sizeof buffer, MSG_DONTWAIT);
    ASSERT_GT(n, 0) << "datagram " << k;
    got.emplace_back(buffer, static_cast<size_t>(n));
  }
  ::unsetenv("NOTIFY_SOCKET");
  ::unsetenv("WATCHDOG_USEC");
  EXPECT_EQ(got[0], "READY=1");
  EXPECT_EQ(got[1], "STATUS=run-000001: PickUp (2 s)");
  EXPECT_EQ(got[2], "WATCHDOG=1");
  ::close(fd);
  ::unlink(path.c_str());
  ::rmdir(pattern);
}

}  // namespace
}  // namespace unfurl::daemon
