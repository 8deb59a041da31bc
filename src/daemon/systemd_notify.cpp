#include "unfurl/daemon/systemd_notify.hpp"

#include <systemd/sd-daemon.h>

#include <chrono>
#include <cstdlib>

#include "unfurl/core/log.hpp"
#include "unfurl/core/strings.hpp"
#include "unfurl/hw/clock.hpp"

namespace unfurl::daemon {

SystemdNotifier::SystemdNotifier() {
  enabled_ = std::getenv("NOTIFY_SOCKET") != nullptr;
  uint64_t usec = 0;
  if (sd_watchdog_enabled(0, &usec) > 0) watchdog_usec_ = usec;
}

int SystemdNotifier::watchdog_interval_ms() const {
  if (watchdog_usec_ == 0) return 0;
  return static_cast<int>(std::max<uint64_t>(1, watchdog_usec_ / 2000));
}

void SystemdNotifier::notify(const std::string& message) {
  if (!enabled_) return;
  std::lock_guard lock(mutex_);
  const int sent = sd_notify(0, message.c_str());
  if (sent < 0) log::debug(cat("sd_notify failed (", -sent, ") for ", message));
}

void SystemdNotifier::ready() {
  notify("READY=1");
}

void SystemdNotifier::status(const std::string& line) {
  std::string one = line;
  for (char& c : one) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  notify("STATUS=" + one);
}

void SystemdNotifier::stopping() {
  notify("STOPPING=1");
}

void SystemdNotifier::watchdog() {
  notify("WATCHDOG=1");
}

void Heartbeat::check_in() {
  check_in(hw::steady_now_ns());
}

ThreadSupervisor::ThreadSupervisor(std::function<void()> keep_alive, NowNs now_ns)
    : keep_alive_(std::move(keep_alive)),
      now_ns_(now_ns ? std::move(now_ns) : NowNs(hw::steady_now_ns)) {}

ThreadSupervisor::~ThreadSupervisor() {
  stop();
}

Heartbeat& ThreadSupervisor::enroll(std::string name, int max_silence_ms) {
  return beats_.emplace_back(std::move(name), max_silence_ms, now_ns_());
}

void ThreadSupervisor::watch_counter(std::string name, int max_silence_ms,
                                     std::function<uint64_t()> counter) {
  Heartbeat& beat = enroll(std::move(name), max_silence_ms);
  const uint64_t now_value = counter();
  counters_.push_back({&beat, std::move(counter), now_value});
}

Status ThreadSupervisor::all_alive() const {
  const int64_t now = now_ns_();
  std::string silent;
  for (const Heartbeat& beat : beats_) {
    const int64_t silence_ms = (now - beat.last_ns()) / 1'000'000;
    if (silence_ms > beat.max_silence_ms()) {
      silent += cat(silent.empty() ? "" : "; ", beat.name(), " silent for ", silence_ms,
                    " ms (limit ", beat.max_silence_ms(), " ms)");
    }
  }
  if (silent.empty()) return {};
  return Error{silent};
}

bool ThreadSupervisor::tick() {
  if (before_tick_) before_tick_();
  for (CounterWatch& watch : counters_) {
    const uint64_t value = watch.counter();
    if (value != watch.last) watch.beat->check_in(now_ns_());
    watch.last = value;
  }
  const Status alive = all_alive();
  if (!alive) {
    if (!reported_silence_) {
      log::error(cat("watchdog: not sending the keep-alive: ", alive.error().message));
      reported_silence_ = true;
    }
    return false;
  }
  if (reported_silence_) log::notice("watchdog: every thread checks in again");
  reported_silence_ = false;
  if (keep_alive_) keep_alive_();
  ++sent_;
  return true;
}

void ThreadSupervisor::start(int interval_ms) {
  if (interval_ms <= 0 || thread_.joinable()) return;
  stopping_ = false;
  thread_ = std::thread([this, interval_ms] {
    std::unique_lock lock(mutex_);
    while (!stopping_) {
      lock.unlock();
      tick();
      lock.lock();
      wake_.wait_for(lock, std::chrono::milliseconds(interval_ms), [&] { return stopping_; });
    }
  });
}

void ThreadSupervisor::stop() {
  if (!thread_.joinable()) return;
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  thread_.join();
}

}  // namespace unfurl::daemon
