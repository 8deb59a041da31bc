// Small helpers shared by the test binaries (header-only; tests/support is not a test module).
#pragma once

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

}  // namespace unfurl::testing_support
