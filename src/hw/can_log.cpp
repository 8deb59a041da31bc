#include "unfurl/hw/can_log.hpp"

#include <cstdio>

#include "unfurl/core/atomic_file.hpp"
#include "unfurl/core/strings.hpp"

namespace unfurl::hw {
namespace {

constexpr char kHex[] = "0123456789ABCDEF";

int hex_digit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

std::string place(std::string_view source, size_t line_number) {
  return line_number > 0 ? cat(source, ":", line_number) : std::string(source);
}

}  // namespace

std::string format_frame(const CanFrame& frame) {
  std::string out;
  char id[16];
  if (frame.error)
    std::snprintf(id, sizeof id, "%08X", frame.id | CAN_ERR_FLAG);
  else if (frame.extended)
    std::snprintf(id, sizeof id, "%08X", frame.id);
  else
    std::snprintf(id, sizeof id, "%03X", frame.id);
  out += id;
  out += '#';
  if (frame.remote) {
    out += 'R';
    if (frame.len > 0) out += kHex[frame.len & 0xF];
    return out;
  }
  if (frame.fd) {
    out += '#';
    out += kHex[frame.fd_flags & 0xF];
  }
  for (size_t i = 0; i < frame.len && i < frame.data.size(); ++i) {
    out += kHex[frame.data[i] >> 4];
    out += kHex[frame.data[i] & 0xF];
  }
  return out;
}

std::string format_log_line(const LoggedFrame& entry) {
  char stamp[48];
  const int64_t seconds = entry.timestamp_us / 1'000'000;
  const int64_t micros = entry.timestamp_us % 1'000'000;
  std::snprintf(stamp, sizeof stamp, "(%010lld.%06lld) ", static_cast<long long>(seconds),
                static_cast<long long>(micros));
  return cat(stamp, entry.interface, " ", format_frame(entry.frame));
}

std::string format_log(std::span<const LoggedFrame> entries) {
  std::string out;
  for (const LoggedFrame& entry : entries) out += format_log_line(entry) + "\n";
  return out;
}

Result<CanFrame> parse_frame(std::string_view token, std::string_view source, size_t line_number) {
  auto fail = [&](const std::string& why) {
    return Error{cat(place(source, line_number), ": token '", token, "': ", why)};
  };
  const size_t hash = token.find('#');
  if (hash == std::string_view::npos) return fail("no '#' between id and data");
  const std::string_view id_text = token.substr(0, hash);
  if (id_text.size() != 3 && id_text.size() != 8)
    return fail(cat("id '", id_text, "' must have 3 (standard) or 8 (extended) hex digits"));
  uint32_t id = 0;
  for (char c : id_text) {
    const int digit = hex_digit(c);
    if (digit < 0) return fail(cat("id '", id_text, "' is not hexadecimal"));
    id = id << 4 | static_cast<uint32_t>(digit);
  }
  CanFrame frame;
  if (id_text.size() == 8) {
    if (id & CAN_ERR_FLAG) {
      frame.error = true;
      frame.id = id & CAN_ERR_MASK;
    } else {
      if (id > CAN_EFF_MASK) return fail(cat("extended id '", id_text, "' exceeds 29 bits"));
      frame.extended = true;
      frame.id = id;
    }
  } else {
    if (id > CAN_SFF_MASK) return fail(cat("standard id '", id_text, "' exceeds 11 bits"));
    frame.id = id;
  }
  std::string_view rest = token.substr(hash + 1);
  if (!rest.empty() && (rest[0] == 'R' || rest[0] == 'r')) {
    if (frame.error) return fail("an error frame cannot be a remote frame");
    frame.remote = true;
    if (rest.size() > 2)
      return fail(cat("remote frame length '", rest.substr(1), "' is not one digit"));
    if (rest.size() == 2) {
      const int len = hex_digit(rest[1]);
      if (len < 0 || len > CAN_MAX_DLEN)
        return fail(cat("remote frame length '", rest.substr(1), "' is not 0..8"));
      frame.len = static_cast<uint8_t>(len);
    }
    return frame;
  }
  if (!rest.empty() && rest[0] == '#') {
    if (frame.error) return fail("an error frame cannot be an FD frame");
    if (rest.size() < 2) return fail("FD frame without its flags digit after '##'");
    const int flags = hex_digit(rest[1]);
    if (flags < 0 || (flags & ~(CANFD_BRS | CANFD_ESI)))
      return fail(cat("FD flags '", rest.substr(1, 1), "' are not a combination of BRS=1, ESI=2"));
    frame.fd = true;
    frame.fd_flags = static_cast<uint8_t>(flags);
    rest = rest.substr(2);
  }
  // can-utils' optional "_<len8_dlc>" suffix after 8 data bytes is accepted and dropped.
  if (const size_t underscore = rest.find('_'); underscore != std::string_view::npos)
    rest = rest.substr(0, underscore);
  size_t len = 0;
  for (size_t i = 0; i < rest.size();) {
    if (rest[i] == '.') {
      ++i;
      continue;
    }
    if (i + 1 >= rest.size() || rest[i + 1] == '.')
      return fail(cat("data '", rest, "' has an odd number of hex digits"));
    const int high = hex_digit(rest[i]), low = hex_digit(rest[i + 1]);
    if (high < 0 || low < 0)
      return fail(cat("data byte '", rest.substr(i, 2), "' is not hexadecimal"));
    const size_t max_len = frame.fd ? CANFD_MAX_DLEN : CAN_MAX_DLEN;
    if (len >= max_len) return fail(cat("more than ", max_len, " data bytes"));
    frame.data[len++] = static_cast<uint8_t>(high << 4 | low);
    i += 2;
  }
  frame.len = static_cast<uint8_t>(len);
  if (Status ok = validate(frame); !ok) return fail(ok.error().message);
  return frame;
}

Result<LoggedFrame> parse_log_line(std::string_view line, std::string_view source,
                                   size_t line_number) {
  auto fail = [&](std::string_view token, const std::string& why) {
    return Error{cat(place(source, line_number), ": token '", token, "': ", why)};
  };
  std::vector<std::string_view> tokens;
  for (size_t i = 0; i < line.size();) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    if (i >= line.size()) break;
    const size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != '\r') ++i;
    tokens.push_back(line.substr(start, i - start));
  }
  if (tokens.size() != 3)
    return Error{cat(place(source, line_number),
                     ": expected '(seconds.micros) interface frame', got ", tokens.size(),
                     " tokens")};
  const std::string_view stamp = tokens[0];
  if (stamp.size() < 3 || stamp.front() != '(' || stamp.back() != ')')
    return fail(stamp, "timestamp must be '(seconds.microseconds)'");
  const std::string_view inner = stamp.substr(1, stamp.size() - 2);
  const size_t dot = inner.find('.');
  if (dot == std::string_view::npos || dot == 0 || inner.size() - dot - 1 != 6)
    return fail(stamp, "timestamp must have seconds and exactly 6 digits of microseconds");
  int64_t seconds = 0, micros = 0;
  for (size_t i = 0; i < inner.size(); ++i) {
    if (i == dot) continue;
    if (inner[i] < '0' || inner[i] > '9') return fail(stamp, "timestamp is not decimal");
    int64_t& part = i < dot ? seconds : micros;
    if (part > 100'000'000'000LL) return fail(stamp, "timestamp is too large");
    part = part * 10 + (inner[i] - '0');
  }
  LoggedFrame entry;
  entry.timestamp_us = seconds * 1'000'000 + micros;
  entry.interface = std::string(tokens[1]);
  auto frame = parse_frame(tokens[2], source, line_number);
  if (!frame) return frame.error();
  entry.frame = *frame;
  return entry;
}

Result<std::vector<LoggedFrame>> parse_log(std::string_view text, std::string_view source) {
  std::vector<LoggedFrame> entries;
  size_t line_number = 0;
  for (const std::string& line : split(text, '\n')) {
    ++line_number;
    const std::string_view trimmed = trim(line);
    if (trimmed.empty() || trimmed.front() == '#') continue;
    auto entry = parse_log_line(trimmed, source, line_number);
    if (!entry) return entry.error();
    entries.push_back(std::move(*entry));
  }
  return entries;
}

Result<std::vector<LoggedFrame>> read_can_log(const std::string& path) {
  auto text = read_file(path);
  if (!text) return text.error();
  return parse_log(*text, path);
}

Status write_can_log(const std::string& path, std::span<const LoggedFrame> entries) {
  return write_file_atomic(path, format_log(entries));
}

}  // namespace unfurl::hw
