#include "unfurl/hw/can_frame.hpp"

#include <algorithm>
#include <cstring>

#include "unfurl/core/strings.hpp"

namespace unfurl::hw {

bool CanFrame::operator==(const CanFrame& other) const {
  return id == other.id && extended == other.extended && fd == other.fd && error == other.error &&
         remote == other.remote && fd_flags == other.fd_flags && len == other.len &&
         std::equal(data.begin(), data.begin() + std::min<size_t>(len, data.size()),
                    other.data.begin());
}

bool is_valid_fd_length(unsigned len) {
  return len <= 8 || len == 12 || len == 16 || len == 20 || len == 24 || len == 32 || len == 48 ||
         len == 64;
}

Status validate(const CanFrame& frame) {
  const char* kind = frame.error ? "error frame" : frame.fd ? "FD frame" : "classic frame";
  if (frame.error) {
    if (frame.fd || frame.remote || frame.extended)
      return Error{"error frame: must not be marked FD, remote or extended"};
    if (frame.id > CAN_ERR_MASK)
      return Error{cat("error frame: class bits 0x", std::hex, frame.id, " do not fit 29 bits")};
    if (frame.len > CAN_MAX_DLEN)
      return Error{cat("error frame: len ", int(frame.len), " > ", CAN_MAX_DLEN)};
    return {};
  }
  const uint32_t id_mask = frame.extended ? CAN_EFF_MASK : CAN_SFF_MASK;
  if (frame.id & ~id_mask)
    return Error{cat(kind, ": id 0x", std::hex, frame.id, " does not fit ", std::dec,
                     frame.extended ? 29 : 11, " bits")};
  if (frame.fd) {
    if (frame.remote) return Error{"FD frame: CAN FD has no remote frames"};
    if (!is_valid_fd_length(frame.len))
      return Error{cat("FD frame: len ", int(frame.len), " is not a CAN FD length")};
    if (frame.fd_flags & ~(CANFD_BRS | CANFD_ESI))
      return Error{cat("FD frame: unknown flags 0x", std::hex, int(frame.fd_flags))};
  } else {
    if (frame.len > CAN_MAX_DLEN)
      return Error{cat("classic frame: len ", int(frame.len), " > ", CAN_MAX_DLEN)};
    if (frame.fd_flags != 0) return Error{"classic frame: FD flags set"};
  }
  return {};
}

uint32_t raw_can_id(const CanFrame& frame) {
  if (frame.error) return frame.id | CAN_ERR_FLAG;
  uint32_t id = frame.id;
  if (frame.extended) id |= CAN_EFF_FLAG;
  if (frame.remote) id |= CAN_RTR_FLAG;
  return id;
}

namespace {

CanFrame from_raw_id(uint32_t can_id) {
  CanFrame frame;
  if (can_id & CAN_ERR_FLAG) {
    frame.error = true;
    frame.id = can_id & CAN_ERR_MASK;
  } else if (can_id & CAN_EFF_FLAG) {
    frame.extended = true;
    frame.id = can_id & CAN_EFF_MASK;
  } else {
    frame.id = can_id & CAN_SFF_MASK;
  }
  frame.remote = !frame.error && (can_id & CAN_RTR_FLAG);
  return frame;
}

}  // namespace

Result<struct can_frame> to_can_frame(const CanFrame& frame) {
  if (Status ok = validate(frame); !ok) return ok.error();
  if (frame.fd) return Error{"FD frame: does not fit struct can_frame"};
  struct can_frame wire;
  std::memset(&wire, 0, sizeof wire);
  wire.can_id = raw_can_id(frame);
  wire.len = frame.len;
  if (!frame.remote) std::memcpy(wire.data, frame.data.data(), frame.len);
  return wire;
}

Result<struct canfd_frame> to_canfd_frame(const CanFrame& frame) {
  if (Status ok = validate(frame); !ok) return ok.error();
  if (frame.remote) return Error{"remote frame: does not fit struct canfd_frame"};
  struct canfd_frame wire;
  std::memset(&wire, 0, sizeof wire);
  wire.can_id = raw_can_id(frame);
  wire.len = frame.len;
  wire.flags = frame.fd ? static_cast<uint8_t>(frame.fd_flags | CANFD_FDF) : 0;
  std::memcpy(wire.data, frame.data.data(), frame.len);
  return wire;
}

Result<CanFrame> from_can_frame(const struct can_frame& wire) {
  CanFrame frame = from_raw_id(wire.can_id);
  frame.len = wire.len;
  if (frame.len > CAN_MAX_DLEN)
    return Error{cat("can_frame: len ", int(wire.len), " > ", CAN_MAX_DLEN)};
  if (!frame.remote) std::memcpy(frame.data.data(), wire.data, frame.len);
  if (Status ok = validate(frame); !ok) return ok.error();
  return frame;
}

Result<CanFrame> from_canfd_frame(const struct canfd_frame& wire) {
  CanFrame frame = from_raw_id(wire.can_id);
  if (frame.remote) return Error{"canfd_frame: remote flag set"};
  frame.fd = !frame.error;
  frame.fd_flags = frame.fd ? static_cast<uint8_t>(wire.flags & ~CANFD_FDF) : 0;
  frame.len = wire.len;
  if (frame.len > CANFD_MAX_DLEN)
    return Error{cat("canfd_frame: len ", int(wire.len), " > ", CANFD_MAX_DLEN)};
  std::memcpy(frame.data.data(), wire.data, frame.len);
  if (Status ok = validate(frame); !ok) return ok.error();
  return frame;
}

Result<CanFrame> frame_from_wire_bytes(const void* bytes, size_t size) {
  if (size == CAN_MTU) {
    struct can_frame wire;
    std::memcpy(&wire, bytes, sizeof wire);
    return from_can_frame(wire);
  }
  if (size == CANFD_MTU) {
    struct canfd_frame wire;
    std::memcpy(&wire, bytes, sizeof wire);
    return from_canfd_frame(wire);
  }
  return Error{cat("wire frame of ", size, " bytes: expected ", CAN_MTU, " (can_frame) or ",
                   CANFD_MTU, " (canfd_frame)")};
}

}  // namespace unfurl::hw
