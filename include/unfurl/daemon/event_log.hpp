// The daemon's recent events (state changes, progress, control commands): each goes to the log
// (stderr → journald), to a bounded ring that `log` returns, and to `log --follow` clients.
#pragma once

#include <cstddef>
#include <deque>
#include <functional>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>

#include "unfurl/core/log.hpp"

namespace unfurl::daemon {

class EventLog {
 public:
  using Sink = std::function<void(const nlohmann::json& event)>;
  explicit EventLog(size_t capacity = 500) : capacity_(capacity) {}

  // Where events go besides the ring (the control server's publish); set before threads start.
  void set_sink(Sink sink) { sink_ = std::move(sink); }
  // {"time":"2026-...Z","level":"notice","message":...}
  void write(log::Level level, const std::string& message);
  nlohmann::json recent() const;  // oldest first

 private:
  size_t capacity_;
  Sink sink_;
  mutable std::mutex mutex_;
  std::deque<nlohmann::json> ring_;
};

}  // namespace unfurl::daemon
