// Files unfurl writes (tables, run records, reports) appear whole or not at all: the bytes go to
// a temporary file in the same directory, are fsynced, renamed over the target, and the directory
// is fsynced.
#pragma once

#include <string>
#include <string_view>

#include "unfurl/core/result.hpp"

namespace unfurl {

Status write_file_atomic(const std::string& path, std::string_view bytes);
Result<std::string> read_file(const std::string& path);

}  // namespace unfurl
