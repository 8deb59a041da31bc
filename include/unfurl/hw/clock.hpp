// The monotonic clock hw runs on where time is not injected.
#pragma once

#include <cstdint>

namespace unfurl::hw {

// CLOCK_MONOTONIC (std::chrono::steady_clock) in nanoseconds.
int64_t steady_now_ns();

}  // namespace unfurl::hw
