// Bus traces in can-utils' log format (`candump -L`, read by `canplayer`), so a recorded bus is a
// test fixture:
//   (1436509052.249713) can0 123#DEADBEEF        classic, 3-digit standard id
//   (1436509052.250110) can0 12345678#00FF       classic, 8-digit extended id
//   (1436509052.250500) can0 123##1DEADBEEF      FD, one hex digit of FD flags (CANFD_BRS = 1)
//   (1436509052.251000) can0 123#R               remote frame ("123#R4": requests 4 bytes)
//   (1436509052.252000) can0 20000040#0000000000000000   error frame (CAN_ERR_FLAG in the id)
// Data bytes may be separated by '.' ("123#DE.AD"); blank lines and lines starting with '#' are
// skipped when reading.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "unfurl/core/result.hpp"
#include "unfurl/hw/can_frame.hpp"

namespace unfurl::hw {

struct LoggedFrame {
  int64_t timestamp_us = 0;  // since the epoch, as candump's (seconds.microseconds)
  std::string interface = "can0";
  CanFrame frame;
  bool operator==(const LoggedFrame&) const = default;
};

// "123#DEADBEEF" / "123##1..." / "123#R" for one frame.
std::string format_frame(const CanFrame& frame);
// One log line without the newline.
std::string format_log_line(const LoggedFrame& entry);
std::string format_log(std::span<const LoggedFrame> entries);

// `source` and `line_number` only name the place in error messages
// ("trace.log:3: token '12G#00': id '12G' is not hexadecimal").
Result<CanFrame> parse_frame(std::string_view token, std::string_view source = "frame",
                             size_t line_number = 0);
Result<LoggedFrame> parse_log_line(std::string_view line, std::string_view source,
                                   size_t line_number);
Result<std::vector<LoggedFrame>> parse_log(std::string_view text, std::string_view source);

Result<std::vector<LoggedFrame>> read_can_log(const std::string& path);
Status write_can_log(const std::string& path, std::span<const LoggedFrame> entries);

}  // namespace unfurl::hw
