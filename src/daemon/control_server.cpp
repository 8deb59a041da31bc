#include "unfurl/daemon/control_server.hpp"

#include <poll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "unfurl/core/log.hpp"
#include "unfurl/core/strings.hpp"

namespace unfurl::daemon {

struct ControlServer::Client {
  hw::UniqueFd fd;
  PeerCredentials peer;
  std::string input;
  bool discarding = false;  // inside an over-long line, skipping to its newline
  std::string output;
  size_t output_sent = 0;  // bytes of `output` already written
  bool following = false;  // log --follow
  bool closing = false;    // flush, then close (the peer shut down its side)
};

std::string PeerCredentials::describe() const {
  return cat("uid ", uid, " gid ", gid, " pid ", pid);
}

Status AccessPolicy::allows(CommandClass command_class, const PeerCredentials& peer) const {
  if (command_class != CommandClass::control) return {};
  if (peer.uid == owner_uid) return {};
  if (peer.uid == 0 && root_allowed) return {};
  for (gid_t gid : peer.groups) {
    if (std::find(admin_gids.begin(), admin_gids.end(), gid) != admin_gids.end()) return {};
  }
  return Error{cat("permission denied: control commands need the daemon's user (uid ", owner_uid,
                   ")", root_allowed ? ", root" : "", " or an admin group; peer is ",
                   peer.describe())};
}

Result<PeerCredentials> peer_credentials(int fd) {
  ucred credentials{};
  socklen_t size = sizeof credentials;
  if (::getsockopt(fd, SOL_SOCKET, SO_PEERCRED, &credentials, &size) != 0) {
    return Error{cat("SO_PEERCRED: ", std::strerror(errno))};
  }
  PeerCredentials peer;
  peer.pid = credentials.pid;
  peer.uid = credentials.uid;
  peer.gid = credentials.gid;
  peer.groups.push_back(credentials.gid);
  // SO_PEERGROUPS (Linux 4.13) gives the supplementary groups; without it only the primary
  // group counts, which errs on the side of refusing.
  std::vector<gid_t> groups(64);
  socklen_t bytes = static_cast<socklen_t>(groups.size() * sizeof(gid_t));
  if (::getsockopt(fd, SOL_SOCKET, SO_PEERGROUPS, groups.data(), &bytes) != 0 && errno == ERANGE) {
    groups.resize(bytes / sizeof(gid_t));
    bytes = static_cast<socklen_t>(groups.size() * sizeof(gid_t));
    if (::getsockopt(fd, SOL_SOCKET, SO_PEERGROUPS, groups.data(), &bytes) != 0) bytes = 0;
  }
  if (bytes > 0) {
    groups.resize(bytes / sizeof(gid_t));
    for (gid_t g : groups) {
      if (g != credentials.gid) peer.groups.push_back(g);
    }
  }
  return peer;
}

ControlServer::ControlServer(hw::UniqueFd listener, RequestHandler& handler, AccessPolicy policy,
                             ControlServerOptions options)
    : listener_(std::move(listener)),
      handler_(handler),
      policy_(std::move(policy)),
      options_(options),
      wake_fd_(::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC)) {}

ControlServer::~ControlServer() {
  stop();
}

void ControlServer::set_heartbeat(std::function<void()> heartbeat) {
  heartbeat_ = std::move(heartbeat);
}

Status ControlServer::start() {
  if (thread_.joinable()) return Error{"control server: already started"};
  if (!wake_fd_.valid()) return Error{"control server: eventfd() failed when the server was made"};
  stop_requested_ = false;
  thread_ = std::thread([this] { thread_main(); });
  return {};
}

void ControlServer::stop() {
  if (!thread_.joinable()) return;
  stop_requested_ = true;
  wake();
  thread_.join();
  clients_.clear();
}

void ControlServer::wake() {
  const uint64_t one = 1;
  [[maybe_unused]] ssize_t n = ::write(wake_fd_.get(), &one, sizeof one);
}

void ControlServer::publish(std::string_view event, const nlohmann::json& data) {
  {
    std::lock_guard lock(events_mutex_);
    // Bounded too: if the server thread cannot keep up, the oldest events go.
    if (pending_events_.size() >= 4096) pending_events_.erase(pending_events_.begin());
    pending_events_.push_back(encode_event(event, data));
  }
  wake();
}

ControlServerStats ControlServer::stats() const {
  std::lock_guard lock(stats_mutex_);
  return stats_;
}

bool ControlServer::queue(Client& client, const std::string& bytes) {
  if (client.output.size() - client.output_sent + bytes.size() > options_.max_output_bytes) {
    log::warning(cat("control: dropping client (", client.peer.describe(),
                     "): it is not reading its replies (",
                     client.output.size() - client.output_sent, " bytes waiting)"));
    std::lock_guard lock(stats_mutex_);
    ++stats_.dropped_slow;
    return false;
  }
  if (client.output_sent > 0 && client.output_sent == client.output.size()) {
    client.output.clear();
    client.output_sent = 0;
  }
  client.output += bytes;
  return true;
}

void ControlServer::count_request(bool error_reply) {
  std::lock_guard lock(stats_mutex_);
  ++stats_.requests;
  if (error_reply) ++stats_.error_replies;
}

bool ControlServer::handle_line(Client& client, std::string_view line) {
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  if (trim(line).empty()) return true;
  ParsedRequest parsed = parse_request(line);
  std::string reply;
  bool error_reply = true;
  if (!parsed.request) {
    reply = encode_error(parsed.id, parsed.error_code, parsed.request.error().message);
  } else {
    const Request& request = *parsed.request;
    const CommandClass command_class = daemon::command_class(request.command);
    if (command_class != CommandClass::read_only) {
      log::notice(cat("control: ", to_string(request.command), " from ", client.peer.describe()));
    }
    if (auto allowed = policy_.allows(command_class, client.peer); !allowed) {
      log::warning(
          cat("control: refused ", to_string(request.command), ": ", allowed.error().message));
      reply = encode_error(request.id, ErrorCode::permission_denied, allowed.error().message);
    } else {
      HandlerReply answer = handler_.handle(request, client.peer);
      if (answer.ok) {
        reply = encode_ok(request.id, answer.result);
        error_reply = false;
        if (request.command == Command::log && request.follow) client.following = true;
      } else {
        reply = encode_error(request.id, answer.error_code, answer.error_message);
      }
    }
  }
  count_request(error_reply);
  return queue(client, reply);
}

bool ControlServer::read_client(Client& client) {
  // One buffer's worth per wake-up: a client that keeps writing without reading must not
  // monopolise the loop; the rest is read on the next round.
  char buffer[16384];
  ssize_t n = 0;
  do {
    n = ::recv(client.fd.get(), buffer, sizeof buffer, 0);
  } while (n < 0 && errno == EINTR);
  if (n < 0) return errno == EAGAIN || errno == EWOULDBLOCK;
  if (n == 0) {
    client.closing = true;  // answer what was asked, then close
    return true;
  }
  std::string_view data(buffer, static_cast<size_t>(n));
  while (!data.empty()) {
    const size_t newline = data.find('\n');
    const std::string_view piece = data.substr(0, newline);
    if (client.discarding) {
      if (newline != std::string_view::npos) client.discarding = false;
    } else if (client.input.size() + piece.size() > options_.max_line_bytes) {
      client.input.clear();
      client.discarding = newline == std::string_view::npos;
      if (!queue(client, encode_error(nullptr, ErrorCode::line_too_long,
                                      cat("request line longer than ", options_.max_line_bytes,
                                          " bytes; skipped")))) {
        return false;
      }
      count_request(true);
    } else {
      client.input.append(piece);
      if (newline != std::string_view::npos) {
        std::string line = std::move(client.input);
        client.input.clear();
        if (!handle_line(client, line)) return false;
      }
    }
    if (newline == std::string_view::npos) break;
    data.remove_prefix(newline + 1);
  }
  return true;
}

bool ControlServer::flush_client(Client& client) {
  while (client.output_sent < client.output.size()) {
    const ssize_t n = ::send(client.fd.get(), client.output.data() + client.output_sent,
                             client.output.size() - client.output_sent, MSG_NOSIGNAL);
    if (n < 0) {
      if (errno == EINTR) continue;
      if (errno == EAGAIN || errno == EWOULDBLOCK) {
        // A client that reads, but slower than replies arrive, never drains the buffer: drop
        // the sent prefix now and then so that only unsent bytes take memory.
        if (client.output_sent >= 64 * 1024) {
          client.output.erase(0, client.output_sent);
          client.output_sent = 0;
        }
        return true;
      }
      return false;
    }
    client.output_sent += static_cast<size_t>(n);
  }
  client.output.clear();
  client.output_sent = 0;
  return !client.closing;
}

void ControlServer::accept_clients() {
  while (true) {
    hw::UniqueFd fd(::accept4(listener_.get(), nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC));
    if (!fd.valid()) {
      if (errno == EINTR) continue;
      if (errno != EAGAIN && errno != EWOULDBLOCK) {
        log::warning(cat("control: accept: ", std::strerror(errno)));
      }
      return;
    }
    if (clients_.size() >= options_.max_clients) {
      const std::string refusal =
          encode_error(nullptr, ErrorCode::busy,
                       cat("too many clients (", options_.max_clients, "); try again later"));
      [[maybe_unused]] ssize_t n =
          ::send(fd.get(), refusal.data(), refusal.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
      std::lock_guard lock(stats_mutex_);
      ++stats_.refused_full;
      continue;
    }
    auto peer = peer_credentials(fd.get());
    if (!peer) {
      log::warning(cat("control: ", peer.error().message, "; closing the connection"));
      continue;
    }
    auto client = std::make_unique<Client>();
    client->fd = std::move(fd);
    client->peer = std::move(*peer);
    clients_.push_back(std::move(client));
    std::lock_guard lock(stats_mutex_);
    ++stats_.accepted;
  }
}

void ControlServer::thread_main() {
  std::vector<pollfd> fds;
  while (!stop_requested_.load()) {
    if (heartbeat_) heartbeat_();
    fds.clear();
    fds.push_back({listener_.get(), POLLIN, 0});
    fds.push_back({wake_fd_.get(), POLLIN, 0});
    for (const auto& c : clients_) {
      short events = c->closing ? 0 : POLLIN;
      if (c->output_sent < c->output.size()) events |= POLLOUT;
      fds.push_back({c->fd.get(), events, 0});
    }
    const int n = ::poll(fds.data(), fds.size(), options_.poll_interval_ms);
    if (n < 0 && errno != EINTR) {
      log::error(cat("control: poll: ", std::strerror(errno)));
      break;
    }
    if (fds[1].revents & POLLIN) {
      uint64_t count = 0;
      [[maybe_unused]] ssize_t r = ::read(wake_fd_.get(), &count, sizeof count);
    }
    std::vector<std::string> events;
    {
      std::lock_guard lock(events_mutex_);
      events.swap(pending_events_);
    }
    for (size_t k = 0; k < clients_.size(); ++k) {
      Client& client = *clients_[k];
      bool keep = true;
      const short revents = fds[k + 2].revents;
      if (revents & (POLLIN | POLLHUP | POLLERR)) keep = read_client(client);
      if (keep && client.following) {
        for (const auto& e : events) {
          if (!(keep = queue(client, e))) break;
        }
      }
      if (keep) keep = flush_client(client);
      if (!keep) client.fd.reset();
    }
    std::erase_if(clients_, [](const auto& c) { return !c->fd.valid(); });
    if (fds[0].revents & POLLIN) accept_clients();
    std::lock_guard lock(stats_mutex_);
    stats_.clients = clients_.size();
  }
}

}  // namespace unfurl::daemon
