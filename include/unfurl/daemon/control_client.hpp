// The client end of the control protocol (control_protocol.hpp): what unfurlctl, the tests and
// benchmarks use to talk to unfurld.
//
// Example usage:
//   auto client = ControlClient::connect("/run/unfurld/control.sock");
//   Request request;  request.command = Command::status;
//   auto reply = client->call(request, 2000);
#pragma once

#include <string>

#include "unfurl/core/result.hpp"
#include "unfurl/daemon/control_protocol.hpp"
#include "unfurl/hw/unix_socket.hpp"

namespace unfurl::daemon {

// Why a connection failed, for unfurlctl's exit codes.
enum class ConnectProblem { none, not_running, permission, other };

class ControlClient {
 public:
  // problem (optional) says why when it fails: no socket or nobody listening → not_running,
  // EACCES → permission.
  static Result<ControlClient> connect(const std::string& path, ConnectProblem* problem = nullptr);

  // Sends the request and waits up to timeout_ms for its reply (events before it are skipped).
  Result<Reply> call(const Request& request, int timeout_ms);
  // The next line the daemon sends (a reply or an event); an error on timeout or hang-up.
  Result<Reply> next(int timeout_ms);
  Status send_line(std::string_view line);  // raw, for tests of malformed input

 private:
  explicit ControlClient(hw::UniqueFd fd) : fd_(std::move(fd)) {}
  hw::UniqueFd fd_;
  std::string buffer_;
};

}  // namespace unfurl::daemon
