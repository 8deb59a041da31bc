// The loopback CAN bus to another process (the world's drive emulator): each frame is one
// SOCK_SEQPACKET datagram holding exactly the bytes a raw CAN socket with CAN_RAW_FD_FRAMES
// would read or write (struct can_frame, CAN_MTU bytes, for classic and error frames; struct
// canfd_frame, CANFD_MTU bytes, for FD frames). Filters are applied on receive in software with
// CAN_RAW_FILTER semantics, so code that works here filters the same on a real bus.
#pragma once

#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "unfurl/hw/can_transport.hpp"
#include "unfurl/hw/unix_socket.hpp"

namespace unfurl::hw {

class LoopbackTransport final : public CanTransport {
 public:
  // Takes a connected SOCK_SEQPACKET socket; `name` is used in messages.
  LoopbackTransport(UniqueFd socket, std::string name);

  static Result<std::unique_ptr<LoopbackTransport>> connect(const std::string& path);
  // Two connected ends in this process (or across a fork), for tests.
  static Result<std::pair<std::unique_ptr<LoopbackTransport>, std::unique_ptr<LoopbackTransport>>>
  pair();

  Status send(const CanFrame& frame) override;
  Result<std::optional<CanFrame>> receive(int timeout_ms) override;
  Status set_filters(std::span<const CanFilter> filters) override;
  Status set_error_mask(uint32_t error_mask) override;
  std::string name() const override { return name_; }

  // Frames received but dropped by the filters so far.
  size_t filtered_count() const;

 private:
  UniqueFd socket_;
  std::string name_;
  mutable std::mutex filter_mutex_;
  std::vector<CanFilter> filters_{CanFilter{0, 0}};
  uint32_t error_mask_;
  size_t filtered_ = 0;
};

// The listening end (the world process listens, the daemon connects — or the other way round;
// the bus is symmetric).
class LoopbackServer {
 public:
  static Result<LoopbackServer> listen(const std::string& path);
  Result<std::unique_ptr<LoopbackTransport>> accept(int timeout_ms);
  const std::string& path() const { return listener_.path(); }

 private:
  explicit LoopbackServer(UnixListener listener) : listener_(std::move(listener)) {}
  UnixListener listener_;
};

}  // namespace unfurl::hw
