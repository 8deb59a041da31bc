// One CAN or CAN FD frame as unfurl handles it, and its conversion to and from the kernel's wire
// structs (<linux/can.h>), which both transports carry byte for byte.
#pragma once

#include <linux/can.h>

#include <array>
#include <cstdint>

#include "unfurl/core/result.hpp"

namespace unfurl::hw {

struct CanFrame {
  // 11-bit (standard) or 29-bit (extended) identifier without flag bits; for an error frame the
  // CAN_ERR_* class bits (<linux/can/error.h>).
  uint32_t id = 0;
  bool extended = false;
  bool fd = false;
  bool error = false;
  bool remote = false;   // classic remote transmission request; `len` is the requested length
  uint8_t fd_flags = 0;  // CANFD_BRS | CANFD_ESI, FD frames only
  uint8_t len = 0;
  std::array<uint8_t, 64> data{};

  // Compares the payload only up to `len` (bytes beyond it are not part of the frame).
  bool operator==(const CanFrame& other) const;
};

// The lengths a CAN FD frame can have (the DLC codes 0..15 map to these).
bool is_valid_fd_length(unsigned len);

// Why the frame cannot go on a bus ("id 0x800 does not fit 11 bits", "len 9 > 8 for a classic
// frame", ...), or ok.
Status validate(const CanFrame& frame);

// The kernel's can_id word: id plus CAN_EFF_FLAG / CAN_RTR_FLAG / CAN_ERR_FLAG.
uint32_t raw_can_id(const CanFrame& frame);

// Wire structs. to_* require validate(frame) to pass (checked: an invalid frame is refused).
Result<struct can_frame> to_can_frame(const CanFrame& frame);  // classic frames only
Result<struct canfd_frame> to_canfd_frame(const CanFrame& frame);
Result<CanFrame> from_can_frame(const struct can_frame& wire);
Result<CanFrame> from_canfd_frame(const struct canfd_frame& wire);

// Reads a frame from exactly CAN_MTU (classic) or CANFD_MTU (FD) bytes, as a raw CAN socket
// with CAN_RAW_FD_FRAMES delivers them; other sizes are an error naming the size.
Result<CanFrame> frame_from_wire_bytes(const void* bytes, size_t size);

}  // namespace unfurl::hw
