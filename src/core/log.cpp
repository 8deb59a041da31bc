#include "unfurl/core/log.hpp"

#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <cstring>
#include <string>

namespace unfurl::log {
namespace {

Level level_from_env() {
  const char* name = std::getenv("UNFURL_LOG_LEVEL");
  if (name == nullptr) return Level::info;
  if (std::strcmp(name, "error") == 0) return Level::error;
  if (std::strcmp(name, "warning") == 0) return Level::warning;
  if (std::strcmp(name, "notice") == 0) return Level::notice;
  if (std::strcmp(name, "debug") == 0) return Level::debug;
  return Level::info;
}

bool prefix_from_env() {
  return std::getenv("JOURNAL_STREAM") != nullptr || isatty(STDERR_FILENO) == 0;
}

std::atomic<Level> g_level{level_from_env()};
std::atomic<bool> g_prefix{prefix_from_env()};

}  // namespace

void set_level(Level new_level) {
  g_level = new_level;
}
Level level() {
  return g_level;
}
void set_prefix_levels(bool enabled) {
  g_prefix = enabled;
}

void write(Level message_level, std::string_view message) {
  if (static_cast<int>(message_level) > static_cast<int>(g_level.load())) return;
  std::string line;
  line.reserve(message.size() + 5);
  if (g_prefix) {
    line += '<';
    line += static_cast<char>('0' + static_cast<int>(message_level));
    line += '>';
  }
  line.append(message);
  line += '\n';
  // One write(2) per line keeps lines from different threads whole.
  [[maybe_unused]] ssize_t written = ::write(STDERR_FILENO, line.data(), line.size());
}

}  // namespace unfurl::log
