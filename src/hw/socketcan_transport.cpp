#include "unfurl/hw/socketcan_transport.hpp"

#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>

#include <cerrno>
#include <cstring>
#include <vector>

#include "unfurl/core/strings.hpp"

namespace unfurl::hw {
namespace {

Error errno_error(const std::string& what) {
  const int saved = errno;
  std::string text = cat(what, ": ", std::strerror(saved));
  if (saved == EAFNOSUPPORT) text += " (this kernel has no SocketCAN: EAFNOSUPPORT)";
  return Error{text};
}

}  // namespace

Status socketcan_available() {
  UniqueFd fd(::socket(AF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW));
  if (!fd.valid()) return errno_error("socket(AF_CAN, SOCK_RAW, CAN_RAW)");
  return {};
}

Result<std::unique_ptr<SocketCanTransport>> SocketCanTransport::open(
    const std::string& interface, const SocketCanOptions& options) {
  const std::string where = cat("socketcan ", interface);
  if (interface.empty() || interface.size() >= IFNAMSIZ)
    return Error{cat(where, ": interface name must be 1..", IFNAMSIZ - 1, " characters")};
  UniqueFd fd(::socket(AF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW));
  if (!fd.valid()) return errno_error(cat(where, ": socket(AF_CAN)"));

  ifreq request{};
  std::memcpy(request.ifr_name, interface.c_str(), interface.size() + 1);
  if (::ioctl(fd.get(), SIOCGIFINDEX, &request) != 0)
    return errno_error(cat(where, ": no such interface (SIOCGIFINDEX)"));
  const int index = request.ifr_ifindex;

  bool fd_enabled = false;
  if (options.enable_fd && ::ioctl(fd.get(), SIOCGIFMTU, &request) == 0 &&
      request.ifr_mtu == static_cast<int>(CANFD_MTU)) {
    const int on = 1;
    if (::setsockopt(fd.get(), SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &on, sizeof on) != 0)
      return errno_error(cat(where, ": CAN_RAW_FD_FRAMES"));
    fd_enabled = true;
  }
  const uint32_t error_mask = options.error_mask ? options.error_mask : default_error_mask();
  if (::setsockopt(fd.get(), SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &error_mask, sizeof error_mask) != 0)
    return errno_error(cat(where, ": CAN_RAW_ERR_FILTER"));
  const int own = options.receive_own_messages ? 1 : 0;
  if (::setsockopt(fd.get(), SOL_CAN_RAW, CAN_RAW_RECV_OWN_MSGS, &own, sizeof own) != 0)
    return errno_error(cat(where, ": CAN_RAW_RECV_OWN_MSGS"));

  sockaddr_can address{};
  address.can_family = AF_CAN;
  address.can_ifindex = index;
  if (::bind(fd.get(), reinterpret_cast<const sockaddr*>(&address), sizeof address) != 0)
    return errno_error(cat(where, ": bind"));
  return std::make_unique<SocketCanTransport>(std::move(fd), interface, fd_enabled);
}

Status SocketCanTransport::send(const CanFrame& frame) {
  unsigned char bytes[CANFD_MTU];
  size_t size = 0;
  if (frame.fd) {
    if (!fd_enabled_) return Error{cat(name(), ": send: interface does not do CAN FD")};
    auto wire = to_canfd_frame(frame);
    if (!wire) return Error{cat(name(), ": send: ", wire.error().message)};
    std::memcpy(bytes, &*wire, CANFD_MTU);
    size = CANFD_MTU;
  } else {
    auto wire = to_can_frame(frame);
    if (!wire) return Error{cat(name(), ": send: ", wire.error().message)};
    std::memcpy(bytes, &*wire, CAN_MTU);
    size = CAN_MTU;
  }
  while (true) {
    const ssize_t n = ::write(socket_.get(), bytes, size);
    if (n == static_cast<ssize_t>(size)) return {};
    if (n < 0 && errno == EINTR) continue;
    // ENOBUFS: the interface's tx queue is full (bus off or nobody acknowledging).
    if (n < 0) return errno_error(cat(name(), ": send"));
    return Error{cat(name(), ": send: short write of ", n, " bytes")};
  }
}

Result<std::optional<CanFrame>> SocketCanTransport::receive(int timeout_ms) {
  auto ready = wait_readable(socket_.get(), timeout_ms);
  if (!ready) return Error{cat(name(), ": ", ready.error().message)};
  if (!*ready) return std::optional<CanFrame>{};
  unsigned char bytes[CANFD_MTU];
  ssize_t n;
  do n = ::read(socket_.get(), bytes, sizeof bytes);
  while (n < 0 && errno == EINTR);
  if (n < 0) return errno_error(cat(name(), ": receive"));
  auto frame = frame_from_wire_bytes(bytes, static_cast<size_t>(n));
  if (!frame) return Error{cat(name(), ": receive: ", frame.error().message)};
  if (frame->error) return Error{cat(name(), ": ", describe_error_frame(*frame))};
  return std::optional<CanFrame>{*frame};
}

Status SocketCanTransport::set_filters(std::span<const CanFilter> filters) {
  std::vector<can_filter> kernel(filters.size());
  for (size_t i = 0; i < filters.size(); ++i)
    kernel[i] = can_filter{filters[i].can_id, filters[i].can_mask & ~CAN_ERR_FLAG};
  if (::setsockopt(socket_.get(), SOL_CAN_RAW, CAN_RAW_FILTER,
                   kernel.empty() ? nullptr : kernel.data(),
                   static_cast<socklen_t>(kernel.size() * sizeof(can_filter))) != 0)
    return errno_error(cat(name(), ": CAN_RAW_FILTER"));
  return {};
}

Status SocketCanTransport::set_error_mask(uint32_t error_mask) {
  const uint32_t mask = error_mask & CAN_ERR_MASK;
  if (::setsockopt(socket_.get(), SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &mask, sizeof mask) != 0)
    return errno_error(cat(name(), ": CAN_RAW_ERR_FILTER"));
  return {};
}

}  // namespace unfurl::hw
