#include "unfurl/hw/loopback_transport.hpp"

#include <sys/socket.h>

#include <cerrno>
#include <chrono>
#include <cstring>

#include "unfurl/core/strings.hpp"

namespace unfurl::hw {

LoopbackTransport::LoopbackTransport(UniqueFd socket, std::string name)
    : socket_(std::move(socket)), name_(std::move(name)), error_mask_(default_error_mask()) {}

Result<std::unique_ptr<LoopbackTransport>> LoopbackTransport::connect(const std::string& path) {
  auto fd = connect_unix(path, SOCK_SEQPACKET);
  if (!fd) return Error{cat("loopback CAN: ", fd.error().message)};
  return std::make_unique<LoopbackTransport>(std::move(*fd), cat("loopback ", path));
}

Result<std::pair<std::unique_ptr<LoopbackTransport>, std::unique_ptr<LoopbackTransport>>>
LoopbackTransport::pair() {
  auto fds = unix_socket_pair(SOCK_SEQPACKET);
  if (!fds) return Error{cat("loopback CAN: ", fds.error().message)};
  return std::pair{std::make_unique<LoopbackTransport>(std::move(fds->first), "loopback pair A"),
                   std::make_unique<LoopbackTransport>(std::move(fds->second), "loopback pair B")};
}

Status LoopbackTransport::send(const CanFrame& frame) {
  unsigned char bytes[CANFD_MTU];
  size_t size = 0;
  if (frame.fd) {
    auto wire = to_canfd_frame(frame);
    if (!wire) return Error{cat(name_, ": send: ", wire.error().message)};
    std::memcpy(bytes, &*wire, CANFD_MTU);
    size = CANFD_MTU;
  } else {
    auto wire = to_can_frame(frame);
    if (!wire) return Error{cat(name_, ": send: ", wire.error().message)};
    std::memcpy(bytes, &*wire, CAN_MTU);
    size = CAN_MTU;
  }
  while (true) {
    // MSG_NOSIGNAL: a closed peer is an EPIPE value, not a SIGPIPE.
    const ssize_t n = ::send(socket_.get(), bytes, size, MSG_NOSIGNAL);
    if (n == static_cast<ssize_t>(size)) return {};
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && (errno == EPIPE || errno == ECONNRESET))
      return Error{cat(name_, ": send: peer closed the bus")};
    if (n < 0) return Error{cat(name_, ": send: ", std::strerror(errno))};
    return Error{cat(name_, ": send: short write of ", n, " of ", size, " bytes")};
  }
}

Result<std::optional<CanFrame>> LoopbackTransport::receive(int timeout_ms) {
  using Clock = std::chrono::steady_clock;
  const auto deadline = Clock::now() + std::chrono::milliseconds(timeout_ms);
  while (true) {
    int wait_ms = timeout_ms;
    if (timeout_ms > 0) {
      const auto left =
          std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
      wait_ms = static_cast<int>(std::max<int64_t>(0, left.count()));
    }
    auto ready = wait_readable(socket_.get(), wait_ms);
    if (!ready) return Error{cat(name_, ": ", ready.error().message)};
    if (!*ready) return std::optional<CanFrame>{};
    unsigned char bytes[CANFD_MTU + 1];
    // One datagram per frame; MSG_TRUNC reports a longer datagram's real size.
    const ssize_t n = ::recv(socket_.get(), bytes, sizeof bytes, MSG_TRUNC | MSG_DONTWAIT);
    if (n < 0 && (errno == EINTR || errno == EAGAIN)) continue;
    // A peer that dies with frames unread in its queue resets the connection instead of
    // closing it; both mean the same here.
    if (n == 0 || (n < 0 && errno == ECONNRESET))
      return Error{cat(name_, ": receive: peer closed the bus")};
    if (n < 0) return Error{cat(name_, ": receive: ", std::strerror(errno))};
    if (static_cast<size_t>(n) > CANFD_MTU)
      return Error{cat(name_, ": receive: datagram of ", n, " bytes is not a CAN frame")};
    auto frame = frame_from_wire_bytes(bytes, static_cast<size_t>(n));
    if (!frame) return Error{cat(name_, ": receive: ", frame.error().message)};
    {
      std::lock_guard lock(filter_mutex_);
      if (!passes(filters_, error_mask_, *frame)) {
        ++filtered_;
        if (timeout_ms == 0) return std::optional<CanFrame>{};
        continue;
      }
    }
    if (frame->error) return Error{cat(name_, ": ", describe_error_frame(*frame))};
    return std::optional<CanFrame>{*frame};
  }
}

Status LoopbackTransport::set_filters(std::span<const CanFilter> filters) {
  if (filters.size() > CAN_RAW_FILTER_MAX)
    return Error{cat(name_, ": ", filters.size(), " filters > CAN_RAW_FILTER_MAX (",
                     CAN_RAW_FILTER_MAX, ")")};
  std::lock_guard lock(filter_mutex_);
  filters_.assign(filters.begin(), filters.end());
  return {};
}

Status LoopbackTransport::set_error_mask(uint32_t error_mask) {
  std::lock_guard lock(filter_mutex_);
  error_mask_ = error_mask & CAN_ERR_MASK;
  return {};
}

size_t LoopbackTransport::filtered_count() const {
  std::lock_guard lock(filter_mutex_);
  return filtered_;
}

Result<LoopbackServer> LoopbackServer::listen(const std::string& path) {
  auto listener = UnixListener::listen(path, SOCK_SEQPACKET);
  if (!listener) return Error{cat("loopback CAN: ", listener.error().message)};
  return LoopbackServer(std::move(*listener));
}

Result<std::unique_ptr<LoopbackTransport>> LoopbackServer::accept(int timeout_ms) {
  auto fd = listener_.accept(timeout_ms);
  if (!fd) return Error{cat("loopback CAN: ", fd.error().message)};
  return std::make_unique<LoopbackTransport>(std::move(*fd), cat("loopback ", path()));
}

}  // namespace unfurl::hw
