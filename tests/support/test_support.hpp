// Small helpers shared by the test binaries (header-only; tests/support is not a test module).
#pragma once

#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <utility>

#include "unfurl/core/result.hpp"

namespace unfurl::testing_support {

// The repository root: make check sets UNFURL_SOURCE_DIR; "." when a binary is run by hand there.
inline std::string source_dir() {
  const char* dir = std::getenv("UNFURL_SOURCE_DIR");
  return dir ? dir : ".";
}

// The value of a Result that a test's set-up needs; its error fails the test loudly.
template <class T>
T require(Result<T> result) {
  if (!result) throw std::runtime_error(result.error().message);
  return std::move(result).value();
}

struct ToolRun {
  int exit_code = -1;
  std::string out;
};

// Runs build/bin/<tool> (UNFURL_BIN, set by make check) with `args` through the shell and
// collects its standard output, and its standard error too when `with_stderr`.
inline ToolRun run_tool(const std::string& tool, const std::string& args, bool with_stderr) {
  const char* bin = std::getenv("UNFURL_BIN");
  const std::string command = std::string(bin ? bin : "build/bin") + "/" + tool + " " + args +
                              (with_stderr ? " 2>&1" : " 2>/dev/null");
  ToolRun result;
  FILE* pipe = popen(command.c_str(), "r");
  char buffer[4096];
  while (pipe && fgets(buffer, sizeof buffer, pipe)) result.out += buffer;
  const int status = pipe ? pclose(pipe) : -1;
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

}  // namespace unfurl::testing_support
