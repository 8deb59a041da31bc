#include "unfurl/hw/unix_socket.hpp"

#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "unfurl/core/strings.hpp"

namespace unfurl::hw {
namespace {

Error errno_error(const std::string& what) {
  return Error{cat(what, ": ", std::strerror(errno))};
}

Result<sockaddr_un> address_of(const std::string& path) {
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  if (path.empty() || path.size() >= sizeof address.sun_path)
    return Error{
        cat("socket path '", path, "': must be 1..", sizeof address.sun_path - 1, " characters")};
  std::memcpy(address.sun_path, path.c_str(), path.size() + 1);
  return address;
}

Result<bool> wait_for(int fd, short events, int timeout_ms) {
  pollfd p{fd, events, 0};
  while (true) {
    const int n = ::poll(&p, 1, timeout_ms);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return errno_error("poll");
    return n > 0;
  }
}

}  // namespace

UniqueFd& UniqueFd::operator=(UniqueFd&& other) noexcept {
  if (this != &other) {
    reset();
    fd_ = std::exchange(other.fd_, -1);
  }
  return *this;
}

UniqueFd::~UniqueFd() {
  reset();
}

void UniqueFd::reset() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

Result<bool> wait_readable(int fd, int timeout_ms) {
  return wait_for(fd, POLLIN, timeout_ms);
}

Result<bool> wait_writable(int fd, int timeout_ms) {
  return wait_for(fd, POLLOUT, timeout_ms);
}

Result<UnixListener> UnixListener::listen(const std::string& path, int socket_type) {
  auto address = address_of(path);
  if (!address) return address.error();
  UniqueFd fd(::socket(AF_UNIX, socket_type | SOCK_CLOEXEC, 0));
  if (!fd.valid()) return errno_error(cat("socket for ", path));
  struct stat info;
  if (::lstat(path.c_str(), &info) == 0 && S_ISSOCK(info.st_mode)) ::unlink(path.c_str());
  if (::bind(fd.get(), reinterpret_cast<const sockaddr*>(&*address), sizeof *address) != 0)
    return errno_error(cat("bind ", path));
  if (::listen(fd.get(), 4) != 0) return errno_error(cat("listen on ", path));
  return UnixListener(std::move(fd), path);
}

UnixListener::~UnixListener() {
  if (fd_.valid()) ::unlink(path_.c_str());
}

Result<UniqueFd> UnixListener::accept(int timeout_ms) {
  auto ready = wait_readable(fd_.get(), timeout_ms);
  if (!ready) return ready.error();
  if (!*ready) return Error{cat("accept on ", path_, ": timed out after ", timeout_ms, " ms")};
  UniqueFd fd(::accept4(fd_.get(), nullptr, nullptr, SOCK_CLOEXEC));
  if (!fd.valid()) return errno_error(cat("accept on ", path_));
  return fd;
}

Result<UniqueFd> connect_unix(const std::string& path, int socket_type) {
  auto address = address_of(path);
  if (!address) return address.error();
  UniqueFd fd(::socket(AF_UNIX, socket_type | SOCK_CLOEXEC, 0));
  if (!fd.valid()) return errno_error(cat("socket for ", path));
  if (::connect(fd.get(), reinterpret_cast<const sockaddr*>(&*address), sizeof *address) != 0)
    return errno_error(cat("connect to ", path));
  return fd;
}

Result<std::pair<UniqueFd, UniqueFd>> unix_socket_pair(int socket_type) {
  int fds[2];
  if (::socketpair(AF_UNIX, socket_type | SOCK_CLOEXEC, 0, fds) != 0)
    return errno_error("socketpair");
  return std::pair<UniqueFd, UniqueFd>{UniqueFd(fds[0]), UniqueFd(fds[1])};
}

}  // namespace unfurl::hw
