#include "unfurl/daemon/control_client.hpp"

#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>

#include "unfurl/core/strings.hpp"

namespace unfurl::daemon {

Result<ControlClient> ControlClient::connect(const std::string& path, ConnectProblem* problem) {
  auto set = [&](ConnectProblem p) {
    if (problem) *problem = p;
  };
  set(ConnectProblem::other);
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  if (path.empty() || path.size() >= sizeof address.sun_path) {
    return Error{cat("control socket path '", path, "': too long or empty")};
  }
  std::memcpy(address.sun_path, path.c_str(), path.size() + 1);
  hw::UniqueFd fd(::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0));
  if (!fd.valid()) return Error{cat("socket: ", std::strerror(errno))};
  if (::connect(fd.get(), reinterpret_cast<const sockaddr*>(&address), sizeof address) != 0) {
    const int error = errno;
    if (error == ENOENT || error == ECONNREFUSED) {
      set(ConnectProblem::not_running);
      return Error{cat("unfurld is not running (", path, ": ", std::strerror(error), ")")};
    }
    if (error == EACCES || error == EPERM) set(ConnectProblem::permission);
    return Error{cat("connect ", path, ": ", std::strerror(error))};
  }
  set(ConnectProblem::none);
  return ControlClient(std::move(fd));
}

Status ControlClient::send_line(std::string_view line) {
  size_t sent = 0;
  while (sent < line.size()) {
    const ssize_t n = ::send(fd_.get(), line.data() + sent, line.size() - sent, MSG_NOSIGNAL);
    if (n < 0) {
      if (errno == EINTR) continue;
      return Error{cat("sending to unfurld: ", std::strerror(errno))};
    }
    sent += static_cast<size_t>(n);
  }
  return {};
}

Result<Reply> ControlClient::next(int timeout_ms) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  while (true) {
    if (const size_t newline = buffer_.find('\n'); newline != std::string::npos) {
      const std::string line = buffer_.substr(0, newline);
      buffer_.erase(0, newline + 1);
      return parse_reply(line);
    }
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
                          deadline - std::chrono::steady_clock::now())
                          .count();
    if (timeout_ms >= 0 && left <= 0) {
      return Error{cat("no reply from unfurld within ", timeout_ms, " ms")};
    }
    pollfd p{fd_.get(), POLLIN, 0};
    const int ready = ::poll(&p, 1, timeout_ms < 0 ? -1 : static_cast<int>(left));
    if (ready < 0 && errno == EINTR) continue;
    if (ready < 0) return Error{cat("poll: ", std::strerror(errno))};
    if (ready == 0) continue;
    char chunk[16384];
    const ssize_t n = ::recv(fd_.get(), chunk, sizeof chunk, 0);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return Error{cat("reading from unfurld: ", std::strerror(errno))};
    if (n == 0) return Error{"unfurld closed the connection"};
    buffer_.append(chunk, static_cast<size_t>(n));
  }
}

Result<Reply> ControlClient::call(const Request& request, int timeout_ms) {
  if (auto s = send_line(encode_request(request)); !s) return s.error();
  while (true) {
    auto reply = next(timeout_ms);
    if (!reply || !reply->is_event) return reply;
  }
}

}  // namespace unfurl::daemon
