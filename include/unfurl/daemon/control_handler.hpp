// unfurld's answers to the control protocol (docs/control-protocol.md): each command maps onto
// the run state machine, the run store, the catalogue and the hardware's health. Runs on the
// control-server thread; every answer is a snapshot or a flag, never a wait for the run.
#pragma once

#include <chrono>
#include <functional>

#include "unfurl/daemon/control_server.hpp"
#include "unfurl/daemon/daemon_config.hpp"
#include "unfurl/daemon/event_log.hpp"
#include "unfurl/daemon/run_record.hpp"
#include "unfurl/daemon/run_state_machine.hpp"
#include "unfurl/daemon/run_steps.hpp"

namespace unfurl::daemon {

class ControlHandler final : public RequestHandler {
 public:
  // `health` (may be empty) gives the hardware's and the watchdog's state for `status`.
  ControlHandler(const DaemonConfig& config, RunStateMachine& machine, RunSteps& steps,
                 const RunStore& store, EventLog& events,
                 std::function<nlohmann::json()> health = nullptr);

  HandlerReply handle(const Request& request, const PeerCredentials& peer) override;

  // Where garments.add puts garments: <state_dir>/garments (the catalogue itself may be
  // read-only, as under ProtectSystem=strict).
  std::string added_garments_dir() const;

 private:
  HandlerReply status() const;
  HandlerReply start(const Request& request, const PeerCredentials& peer);
  HandlerReply garments_list() const;
  HandlerReply garments_add(const Request& request, const PeerCredentials& peer);
  HandlerReply tables_status() const;

  const DaemonConfig& config_;
  RunStateMachine& machine_;
  RunSteps& steps_;
  const RunStore& store_;
  EventLog& events_;
  std::function<nlohmann::json()> health_;
  std::chrono::steady_clock::time_point started_ = std::chrono::steady_clock::now();
};

}  // namespace unfurl::daemon
