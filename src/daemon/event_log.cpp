#include "unfurl/daemon/event_log.hpp"

#include "unfurl/daemon/run_record.hpp"

namespace unfurl::daemon {
namespace {

const char* level_name(log::Level level) {
  switch (level) {
    case log::Level::error:
      return "error";
    case log::Level::warning:
      return "warning";
    case log::Level::notice:
      return "notice";
    case log::Level::info:
      return "info";
    case log::Level::debug:
      return "debug";
  }
  return "info";
}

}  // namespace

void EventLog::write(log::Level level, const std::string& message) {
  log::write(level, message);
  nlohmann::json event = {
      {"time", utc_timestamp_now()}, {"level", level_name(level)}, {"message", message}};
  {
    std::lock_guard lock(mutex_);
    ring_.push_back(event);
    while (ring_.size() > capacity_) ring_.pop_front();
  }
  if (sink_) sink_(event);
}

nlohmann::json EventLog::recent() const {
  std::lock_guard lock(mutex_);
  nlohmann::json out = nlohmann::json::array();
  for (const auto& e : ring_) out.push_back(e);
  return out;
}

}  // namespace unfurl::daemon
