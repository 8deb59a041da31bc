// The controller's end of the drive bus: owns a CanTransport, sends the heartbeat at a fixed
// period, keeps the latest state report and active faults of every drive, and says when a
// watched drive's report is missing beyond its deadline (a fault). CanArm and CanGripper are
// views onto it. One background thread (start/stop, joinable) runs run_once(); tests may call
// run_once() themselves with an injected clock instead.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "unfurl/core/result.hpp"
#include "unfurl/hw/can_protocol.hpp"
#include "unfurl/hw/can_transport.hpp"
#include "unfurl/hw/clock.hpp"

namespace unfurl::hw {

struct CanBusOptions {
  int heartbeat_period_ms = 10;
  int state_deadline_ms = 100;  // a watched drive silent this long is faulted
};

class CanBus {
 public:
  using NowNs = std::function<int64_t()>;

  explicit CanBus(std::unique_ptr<CanTransport> transport, CanBusOptions options = {},
                  NowNs now_ns = steady_now_ns);
  ~CanBus();  // stops the thread
  CanBus(const CanBus&) = delete;
  CanBus& operator=(const CanBus&) = delete;

  // Sets the transport's filters to the reports the controller reads, then starts the thread.
  Status start();
  void stop();
  bool running() const { return thread_.joinable(); }

  // Sends a heartbeat if one is due, then receives and dispatches frames for up to timeout_ms
  // (less if the next heartbeat is due sooner). A transport failure is latched: health() reports
  // it from then on and every call returns it.
  Status run_once(int timeout_ms);

  Status send(const Message& message);
  // Sends the e-stop frame at once, from the calling thread.
  Status estop(EStopSource source = EStopSource::controller);
  Status reset_estop();

  // Drives whose silence is a fault (CanArm/CanGripper watch their nodes while active).
  void watch(uint8_t node);
  void unwatch(uint8_t node);

  struct JointReport {
    JointState state;
    int64_t received_ns = 0;
  };
  struct GripperReport {
    GripperState state;
    int64_t received_ns = 0;
  };
  std::optional<JointReport> joint_report(uint8_t node) const;
  std::optional<GripperReport> gripper_report(uint8_t node) const;

  // ok when this drive's latest report can be used: the bus works and the report is not
  // overdue (an error also before the first report).
  Status report_status(uint8_t node) const;
  // ok, or what is wrong with this drive: the bus failed, its report is overdue, it reports an
  // active fault, or its state says faulted / e-stopped. A watched drive that has not reported
  // yet is healthy until the deadline passes.
  Status node_health(uint8_t node) const;
  // ok, or the latched transport failure.
  Status bus_health() const;

  uint32_t heartbeats_sent() const { return heartbeat_counter_.load(); }
  size_t malformed_frames() const;
  std::string last_malformed() const;
  const std::string& transport_name() const { return transport_name_; }
  int64_t now_ns() const { return now_ns_(); }

 private:
  struct Node {
    std::optional<JointReport> joint;
    std::optional<GripperReport> gripper;
    std::vector<DriveFault> active_faults;
    bool watched = false;
    int64_t watched_since_ns = 0;
  };

  void dispatch(const CanFrame& frame, int64_t now);
  // Why the node's report cannot be used (mutex_ held); pending_ok: a watched node that has not
  // reported yet but is within its deadline is fine.
  std::optional<Error> stale_locked(uint8_t node, int64_t now, bool pending_ok) const;
  Status latch(const Error& error);
  void thread_main();

  std::unique_ptr<CanTransport> transport_;
  std::string transport_name_;
  CanBusOptions options_;
  NowNs now_ns_;

  mutable std::mutex mutex_;  // guards nodes_, failure_, malformed_*
  std::array<Node, kLastNode + 1> nodes_;
  std::optional<Error> failure_;
  size_t malformed_count_ = 0;
  std::string last_malformed_;

  std::atomic<uint32_t> heartbeat_counter_{0};
  int64_t next_heartbeat_ns_ = 0;  // touched only by the run_once caller
  std::atomic<bool> stop_requested_{false};
  std::thread thread_;
};

}  // namespace unfurl::hw
