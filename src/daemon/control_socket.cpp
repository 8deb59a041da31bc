#include "unfurl/daemon/control_socket.hpp"

#include <fcntl.h>
#include <grp.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <systemd/sd-daemon.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <vector>

#include "unfurl/core/strings.hpp"

namespace unfurl::daemon {
namespace {

Error errno_error(const std::string& what, int error = errno) {
  return Error{cat(what, ": ", std::strerror(error))};
}

Result<sockaddr_un> address_of(const std::string& path) {
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  if (path.empty() || path.size() >= sizeof address.sun_path) {
    return Error{cat("control socket path '", path, "': must be 1..", sizeof address.sun_path - 1,
                     " bytes long")};
  }
  std::memcpy(address.sun_path, path.c_str(), path.size() + 1);
  return address;
}

// Removes a stale socket file at `path`; refuses a live one and anything that is not a socket.
Status clear_stale(const std::string& path, const sockaddr_un& address) {
  struct stat info {};
  if (::lstat(path.c_str(), &info) != 0) {
    if (errno == ENOENT) return {};
    return errno_error(cat("control socket ", path));
  }
  if (!S_ISSOCK(info.st_mode)) {
    return Error{cat("control socket ", path, ": exists and is not a socket; not removing it")};
  }
  hw::UniqueFd probe(::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0));
  if (!probe.valid()) return errno_error("socket(AF_UNIX)");
  if (::connect(probe.get(), reinterpret_cast<const sockaddr*>(&address), sizeof address) == 0) {
    return Error{cat("control socket ", path, ": another daemon is answering there")};
  }
  if (errno != ECONNREFUSED) {
    return errno_error(cat("control socket ", path, ": probing the existing socket"));
  }
  if (::unlink(path.c_str()) != 0 && errno != ENOENT) {
    return errno_error(cat("removing the stale control socket ", path));
  }
  return {};
}

}  // namespace

ControlSocket::~ControlSocket() {
  if (fd.valid() && !path.empty()) ::unlink(path.c_str());
}

Result<gid_t> group_id(const std::string& name) {
  std::vector<char> buffer(16384);
  group entry{};
  group* found = nullptr;
  const int error = ::getgrnam_r(name.c_str(), &entry, buffer.data(), buffer.size(), &found);
  if (error != 0) return errno_error(cat("group '", name, "'"), error);
  if (found == nullptr) return Error{cat("group '", name, "': no such group")};
  return found->gr_gid;
}

Result<ControlSocket> acquire_control_socket(const ControlSocketOptions& options) {
  const int passed = sd_listen_fds(1);
  if (passed < 0) return errno_error("sd_listen_fds", -passed);
  if (passed > 1) {
    return Error{cat("socket activation: expected 1 socket (unfurld.socket), got ", passed)};
  }
  ControlSocket out;
  if (passed == 1) {
    const int fd = SD_LISTEN_FDS_START;
    const int unix_stream = sd_is_socket_unix(fd, SOCK_STREAM, 1, nullptr, 0);
    if (unix_stream < 0) return errno_error("socket activation: sd_is_socket_unix", -unix_stream);
    if (unix_stream == 0) {
      return Error{cat("socket activation: fd ", fd,
                       " is not a listening UNIX stream socket (ListenStream=)")};
    }
    const int flags = ::fcntl(fd, F_GETFL);
    if (flags < 0 || ::fcntl(fd, F_SETFL, flags | O_NONBLOCK) != 0) {
      return errno_error("socket activation: O_NONBLOCK");
    }
    out.fd = hw::UniqueFd(fd);
    out.activated = true;
    return out;
  }

  auto address = address_of(options.path);
  if (!address) return address.error();
  if (auto s = clear_stale(options.path, *address); !s) return s.error();
  hw::UniqueFd fd(::socket(AF_UNIX, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0));
  if (!fd.valid()) return errno_error("socket(AF_UNIX, SOCK_STREAM)");
  // bind() creates the file with the process umask; a tight umask around it means the socket
  // is never, even for an instant, more open than the mode we then set.
  const mode_t previous = ::umask(0177);
  const int bound = ::bind(fd.get(), reinterpret_cast<const sockaddr*>(&*address), sizeof *address);
  const int bind_errno = errno;
  ::umask(previous);
  if (bound != 0) return errno_error(cat("bind ", options.path), bind_errno);
  out.fd = std::move(fd);
  out.path = options.path;  // from here on the destructor removes it
  if (!options.group.empty()) {
    auto gid = group_id(options.group);
    if (!gid) return Error{cat("control socket group: ", gid.error().message)};
    if (::chown(options.path.c_str(), static_cast<uid_t>(-1), *gid) != 0) {
      return errno_error(cat("chown ", options.path, " to group ", options.group));
    }
  }
  if (::chmod(options.path.c_str(), options.mode) != 0) {
    return errno_error(cat("chmod ", options.path));
  }
  if (::listen(out.fd.get(), options.backlog) != 0) {
    return errno_error(cat("listen on ", options.path));
  }
  return out;
}

}  // namespace unfurl::daemon
