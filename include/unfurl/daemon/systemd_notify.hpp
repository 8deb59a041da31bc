// systemd integration (sd_notify(3)): READY=1, STATUS=<one line>, STOPPING=1, WATCHDOG=1, and the
// thread supervisor that sends WATCHDOG=1 only while every enrolled thread has checked in
// recently — a hung thread (a solver stuck in a task, a blocked run thread) stops the keep-alive
// and systemd restarts the service after WatchdogSec (Restart=on-failure).
//
// Without NOTIFY_SOCKET (not under systemd) every call is a no-op.
//
// Example usage:
//   SystemdNotifier notifier;
//   ThreadSupervisor supervisor([&] { notifier.watchdog(); });
//   Heartbeat& server_beat = supervisor.enroll("control server", 2000);
//   supervisor.start(notifier.watchdog_interval_ms());
//   ... server thread: server_beat.check_in();
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "unfurl/core/result.hpp"

namespace unfurl::daemon {

class SystemdNotifier {
 public:
  SystemdNotifier();
  bool enabled() const { return enabled_; }
  // WATCHDOG_USEC (for this pid) in microseconds; 0 when the watchdog is off.
  uint64_t watchdog_usec() const { return watchdog_usec_; }
  // Half the watchdog period (sd_watchdog_enabled(3) recommends pinging at least that often);
  // 0 when off.
  int watchdog_interval_ms() const;

  void ready();
  // One human line; newlines are replaced, since STATUS= is one line.
  void status(const std::string& line);
  void stopping();
  void watchdog();
  // "READY=1\nSTATUS=..." as is (tests, unusual fields).
  void notify(const std::string& message);

 private:
  bool enabled_ = false;
  uint64_t watchdog_usec_ = 0;
  std::mutex mutex_;  // keeps the datagrams of several threads in call order
};

class Heartbeat {
 public:
  Heartbeat(std::string name, int max_silence_ms, int64_t now_ns)
      : name_(std::move(name)), max_silence_ms_(max_silence_ms), last_ns_(now_ns) {}
  void check_in(int64_t now_ns) { last_ns_.store(now_ns, std::memory_order_relaxed); }
  void check_in();
  const std::string& name() const { return name_; }
  int max_silence_ms() const { return max_silence_ms_; }
  int64_t last_ns() const { return last_ns_.load(std::memory_order_relaxed); }

 private:
  std::string name_;
  int max_silence_ms_;
  std::atomic<int64_t> last_ns_;
};

class ThreadSupervisor {
 public:
  using NowNs = std::function<int64_t()>;
  explicit ThreadSupervisor(std::function<void()> keep_alive, NowNs now_ns = nullptr);
  ~ThreadSupervisor();
  ThreadSupervisor(const ThreadSupervisor&) = delete;
  ThreadSupervisor& operator=(const ThreadSupervisor&) = delete;

  // A thread that must check in at least every max_silence_ms. The reference stays valid for
  // the supervisor's life. Enrol before start().
  Heartbeat& enroll(std::string name, int max_silence_ms);
  // A thread we cannot instrument (the CAN bus thread, the camera thread) counts as checked in
  // whenever `counter` (heartbeats sent, frames received) has moved since the last tick.
  void watch_counter(std::string name, int max_silence_ms, std::function<uint64_t()> counter);
  // Called at the start of every tick (e.g. to post a probe task to the solver pool).
  void set_before_tick(std::function<void()> before_tick) { before_tick_ = std::move(before_tick); }

  // ok while every thread checked in within its limit; otherwise names the silent ones.
  Status all_alive() const;
  // One supervision round: keep_alive() when all_alive(); the first silence is logged once.
  bool tick();

  // A thread that ticks every interval_ms (no thread when interval_ms <= 0).
  void start(int interval_ms);
  void stop();
  uint64_t keep_alives_sent() const { return sent_.load(); }

 private:
  std::function<void()> keep_alive_;
  NowNs now_ns_;
  struct CounterWatch {
    Heartbeat* beat;
    std::function<uint64_t()> counter;
    uint64_t last = 0;
  };
  std::deque<Heartbeat> beats_;  // deque: references stay valid as it grows
  std::vector<CounterWatch> counters_;
  std::function<void()> before_tick_;
  std::atomic<uint64_t> sent_{0};
  bool reported_silence_ = false;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool stopping_ = false;
  std::thread thread_;
};

}  // namespace unfurl::daemon
