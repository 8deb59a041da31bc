// The control-socket server: one thread, poll() over non-blocking sockets, so that no client can
// stall another or the run. Every client has a bounded input line (a longer line gets a
// line_too_long reply and is skipped up to its newline) and a bounded output buffer: a client
// that stops reading is disconnected when its buffer would overflow, and nobody waits for it.
//
// Requests are answered in order by a RequestHandler on the server thread, so handlers must be
// quick (snapshots under a mutex, a flag for the run thread); the permission check runs first,
// with the peer's credentials (SO_PEERCRED, SO_PEERGROUPS) taken once at accept.
//
// Example usage:
//   ControlServer server(std::move(socket.fd), handler, policy);
//   server.start();
//   server.publish("log", {{"message", "run-000003: PickUp"}});  // to `log --follow` clients
#pragma once

#include <sys/types.h>

#include <atomic>
#include <cstddef>
#include <functional>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "unfurl/core/result.hpp"
#include "unfurl/daemon/control_protocol.hpp"
#include "unfurl/hw/unix_socket.hpp"

namespace unfurl::daemon {

struct PeerCredentials {
  pid_t pid = 0;
  uid_t uid = 0;
  gid_t gid = 0;
  std::vector<gid_t> groups;  // supplementary groups (SO_PEERGROUPS), primary gid included
  // "uid 1000 gid 1000 pid 4242" — what is logged with every control command.
  std::string describe() const;
};

// Read-only commands: every peer (the socket's mode and group already decide who connects).
// Control commands (start, cancel, garments.add): the daemon's owner uid, root when allowed,
// and members of the admin groups. estop: always, from anyone who can connect.
struct AccessPolicy {
  uid_t owner_uid = 0;
  std::vector<gid_t> admin_gids;
  bool root_allowed = true;
  Status allows(CommandClass command_class, const PeerCredentials& peer) const;
};

struct HandlerReply {
  bool ok = true;
  nlohmann::json result = nlohmann::json::object();
  ErrorCode error_code = ErrorCode::failed;
  std::string error_message;
  static HandlerReply success(nlohmann::json result) { return {true, std::move(result), {}, {}}; }
  static HandlerReply failure(ErrorCode code, std::string message) {
    return {false, nullptr, code, std::move(message)};
  }
};

class RequestHandler {
 public:
  virtual ~RequestHandler() = default;
  // Called on the server thread, after the permission check.
  virtual HandlerReply handle(const Request& request, const PeerCredentials& peer) = 0;
};

struct ControlServerOptions {
  size_t max_line_bytes = 64 * 1024;
  size_t max_output_bytes = 1024 * 1024;  // per client; beyond it the client is dropped
  size_t max_clients = 256;
  int poll_interval_ms = 200;  // the longest the loop sleeps (for the heartbeat and stop)
};

struct ControlServerStats {
  size_t clients = 0;
  size_t accepted = 0;
  size_t requests = 0;
  size_t error_replies = 0;
  size_t dropped_slow = 0;  // disconnected because their output buffer was full
  size_t refused_full = 0;  // connections refused at max_clients
};

class ControlServer {
 public:
  ControlServer(hw::UniqueFd listener, RequestHandler& handler, AccessPolicy policy,
                ControlServerOptions options = {});
  ~ControlServer();  // stops the thread
  ControlServer(const ControlServer&) = delete;
  ControlServer& operator=(const ControlServer&) = delete;

  // Called on the server thread at least every poll_interval_ms (the watchdog check-in).
  void set_heartbeat(std::function<void()> heartbeat);
  Status start();
  void stop();

  // Queues an event for every client following the log; thread-safe, never blocks.
  void publish(std::string_view event, const nlohmann::json& data);

  ControlServerStats stats() const;

 private:
  struct Client;
  void thread_main();
  void accept_clients();
  // false when the client must be closed.
  bool read_client(Client& client);
  bool flush_client(Client& client);
  // false when the client overflowed its output buffer and must be dropped.
  bool queue(Client& client, const std::string& bytes);
  bool handle_line(Client& client, std::string_view line);
  void count_request(bool error_reply);
  void wake();

  hw::UniqueFd listener_;
  RequestHandler& handler_;
  AccessPolicy policy_;
  ControlServerOptions options_;
  hw::UniqueFd wake_fd_;  // eventfd: publish() and stop() interrupt poll()
  std::function<void()> heartbeat_;

  std::vector<std::unique_ptr<Client>> clients_;  // server thread only

  std::mutex events_mutex_;
  std::vector<std::string> pending_events_;

  mutable std::mutex stats_mutex_;
  ControlServerStats stats_;

  std::atomic<bool> stop_requested_{false};
  std::thread thread_;
};

// The peer's credentials of a connected UNIX socket.
Result<PeerCredentials> peer_credentials(int fd);

}  // namespace unfurl::daemon
