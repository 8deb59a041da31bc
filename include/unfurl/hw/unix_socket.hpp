// Owned file descriptors and local (AF_UNIX) sockets: the loopback CAN bus (SOCK_SEQPACKET, one
// datagram per frame) and the camera stream (SOCK_STREAM) to the world process.
#pragma once

#include <string>
#include <utility>

#include "unfurl/core/result.hpp"

namespace unfurl::hw {

class UniqueFd {
 public:
  UniqueFd() = default;
  explicit UniqueFd(int fd) : fd_(fd) {}
  UniqueFd(UniqueFd&& other) noexcept : fd_(std::exchange(other.fd_, -1)) {}
  UniqueFd& operator=(UniqueFd&& other) noexcept;
  UniqueFd(const UniqueFd&) = delete;
  UniqueFd& operator=(const UniqueFd&) = delete;
  ~UniqueFd();

  int get() const { return fd_; }
  bool valid() const { return fd_ >= 0; }
  void reset();

 private:
  int fd_ = -1;
};

// Waits until fd is readable (POLLIN) or writable; ok(false) on timeout. A hang-up counts as
// readable, so the following read reports it.
Result<bool> wait_readable(int fd, int timeout_ms);
Result<bool> wait_writable(int fd, int timeout_ms);

// A listening socket at `path` (an existing socket file there is replaced); removes the path
// when destroyed.
class UnixListener {
 public:
  static Result<UnixListener> listen(const std::string& path, int socket_type);
  UnixListener(UnixListener&&) = default;
  UnixListener& operator=(UnixListener&&) = default;
  ~UnixListener();

  // An error after timeout_ms without a connection ("accept on PATH: timed out after N ms").
  Result<UniqueFd> accept(int timeout_ms);
  const std::string& path() const { return path_; }

 private:
  UnixListener(UniqueFd fd, std::string path) : fd_(std::move(fd)), path_(std::move(path)) {}
  UniqueFd fd_;
  std::string path_;
};

Result<UniqueFd> connect_unix(const std::string& path, int socket_type);
Result<std::pair<UniqueFd, UniqueFd>> unix_socket_pair(int socket_type);

}  // namespace unfurl::hw
