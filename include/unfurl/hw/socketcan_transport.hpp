// SocketCAN: a raw AF_CAN socket bound to one interface (can0, vcan0), with kernel filters
// (CAN_RAW_FILTER), error frames (CAN_RAW_ERR_FILTER: bus-off, tx timeout come back from
// receive() as errors), CAN FD when the interface's MTU is CANFD_MTU, and poll-based timeouts.
// It always builds; where the kernel has no AF_CAN, open() returns an error that says so.
#pragma once

#include <memory>
#include <string>

#include "unfurl/hw/can_transport.hpp"
#include "unfurl/hw/unix_socket.hpp"

namespace unfurl::hw {

struct SocketCanOptions {
  bool enable_fd = true;    // used only if the interface supports it
  uint32_t error_mask = 0;  // 0: default_error_mask()
  bool receive_own_messages = false;
};

class SocketCanTransport final : public CanTransport {
 public:
  static Result<std::unique_ptr<SocketCanTransport>> open(const std::string& interface,
                                                          const SocketCanOptions& options = {});

  Status send(const CanFrame& frame) override;
  Result<std::optional<CanFrame>> receive(int timeout_ms) override;
  Status set_filters(std::span<const CanFilter> filters) override;
  Status set_error_mask(uint32_t error_mask) override;
  std::string name() const override { return "socketcan " + interface_; }

  bool fd_enabled() const { return fd_enabled_; }

  SocketCanTransport(UniqueFd socket, std::string interface, bool fd_enabled)
      : socket_(std::move(socket)), interface_(std::move(interface)), fd_enabled_(fd_enabled) {}

 private:
  UniqueFd socket_;
  std::string interface_;
  bool fd_enabled_;
};

// Whether this kernel can open AF_CAN sockets; the error says why not ("socket(AF_CAN): Address
// family not supported by protocol — this kernel has no SocketCAN (EAFNOSUPPORT)").
Status socketcan_available();

}  // namespace unfurl::hw
