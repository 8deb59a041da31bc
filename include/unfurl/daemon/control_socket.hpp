// The listening control socket: the one systemd passed (socket activation, unfurld.socket), or,
// without systemd, one unfurld creates itself at the configured path with mode 0660 and the
// configured group.
//
// Without activation, an existing file at the path is removed only when it is a socket nobody
// answers on (a stale one left by a crash); a live daemon there, or a file that is not a socket,
// is an error, never overwritten.
#pragma once

#include <sys/types.h>

#include <string>

#include "unfurl/core/result.hpp"
#include "unfurl/hw/unix_socket.hpp"

namespace unfurl::daemon {

struct ControlSocketOptions {
  std::string path;   // used when not socket-activated
  std::string group;  // "" = the daemon's own group; otherwise chown'ed to it
  mode_t mode = 0660;
  int backlog = 64;
};

struct ControlSocket {
  hw::UniqueFd fd;         // listening, non-blocking, close-on-exec
  bool activated = false;  // passed by systemd (LISTEN_FDS)
  std::string path;        // the path we created and remove at exit; "" when activated
  ControlSocket() = default;
  ControlSocket(ControlSocket&&) noexcept = default;
  ControlSocket& operator=(ControlSocket&&) noexcept = default;
  ~ControlSocket();  // unlinks `path` when we created it
};

// sd_listen_fds(): exactly one fd, and it must be a listening UNIX stream socket
// (sd_is_socket_unix) — anything else is an error naming what was passed. With no fds passed,
// the socket is created from `options`.
Result<ControlSocket> acquire_control_socket(const ControlSocketOptions& options);

// The group's id; an error naming the group when it does not exist.
Result<gid_t> group_id(const std::string& name);

}  // namespace unfurl::daemon
