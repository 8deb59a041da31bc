// Logging to stderr with sd-daemon level prefixes ("<6>…"), which journald turns into
// priorities when unfurl runs as a service. Thread-safe: one line is written in one call.
#pragma once

#include <string_view>

namespace unfurl::log {

enum class Level { error = 3, warning = 4, notice = 5, info = 6, debug = 7 };

// Lines above this level are dropped; default info, UNFURL_LOG_LEVEL=debug|info|... overrides.
void set_level(Level level);
Level level();
// Prefix lines with "<N>" (default when stderr is not a terminal or JOURNAL_STREAM is set).
void set_prefix_levels(bool enabled);

void write(Level level, std::string_view message);
inline void error(std::string_view message) {
  write(Level::error, message);
}
inline void warning(std::string_view message) {
  write(Level::warning, message);
}
inline void notice(std::string_view message) {
  write(Level::notice, message);
}
inline void info(std::string_view message) {
  write(Level::info, message);
}
inline void debug(std::string_view message) {
  write(Level::debug, message);
}

}  // namespace unfurl::log
