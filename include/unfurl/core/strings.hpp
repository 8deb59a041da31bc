// Small string helpers (g++ 12 has no std::format).
#pragma once

#include <sstream>
#include <string>
#include <string_view>
#include <vector>

namespace unfurl {

// Concatenates the stream representations of its arguments: cat("got ", 3, " m") == "got 3 m".
template <class... Args>
std::string cat(const Args&... args) {
  std::ostringstream out;
  out.precision(10);
  (out << ... << args);
  return out.str();
}

std::vector<std::string> split(std::string_view text, char separator);
std::string_view trim(std::string_view text);

}  // namespace unfurl
