// One interface for every way frames reach the drives: SocketCAN on the robot, the loopback
// socket to the world process in tests and demos. The protocol code (CanBus, DriveEmulator) is
// written against this only.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>

#include "unfurl/core/result.hpp"
#include "unfurl/hw/can_filter.hpp"
#include "unfurl/hw/can_frame.hpp"

namespace unfurl::hw {

// send() may be called from one thread while another is inside receive(); set_filters and
// set_error_mask may be called at any time. Errors are values: a closed peer, a bus-off or tx
// timeout error frame (if selected by the error mask) all come back from receive() as an Error
// whose message says which.
class CanTransport {
 public:
  CanTransport() = default;
  CanTransport(const CanTransport&) = delete;
  CanTransport& operator=(const CanTransport&) = delete;
  virtual ~CanTransport() = default;

  virtual Status send(const CanFrame& frame) = 0;
  // nullopt = nothing arrived within timeout_ms (0 polls, negative waits forever).
  virtual Result<std::optional<CanFrame>> receive(int timeout_ms) = 0;
  // CAN_RAW_FILTER semantics (can_filter.hpp); an empty span receives no data frames.
  virtual Status set_filters(std::span<const CanFilter> filters) = 0;
  // CAN_RAW_ERR_FILTER: which CAN_ERR_* classes come back from receive() as errors.
  virtual Status set_error_mask(uint32_t error_mask) = 0;
  // "socketcan can0", "loopback /run/unfurl/can.sock" — for messages.
  virtual std::string name() const = 0;
};

// The error classes both transports select by default: CAN_ERR_TX_TIMEOUT | CAN_ERR_BUSOFF, the
// ones after which the bus cannot be trusted (warnings and error counters are not selected, so
// every error receive() returns is one the caller must treat as a bus fault).
uint32_t default_error_mask();

// "error frame: bus off; controller problem (rx overflow)" for an error frame.
std::string describe_error_frame(const CanFrame& frame);

}  // namespace unfurl::hw
