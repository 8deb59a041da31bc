// The drive side of the CAN protocol (firmware-config/can-protocol.md), for the world process:
// all 17 joint drives (arms, head, base travel) and both gripper drives of the robot behind one
// bus. It is deterministic — time comes in as an argument — so the world steps it with its physics
// clock and tests step it by hand. Not thread-safe: one thread owns it (serve_drive_emulator, or
// the world's loop).
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "unfurl/core/result.hpp"
#include "unfurl/hw/can_filter.hpp"
#include "unfurl/hw/can_protocol.hpp"
#include "unfurl/hw/can_transport.hpp"

namespace unfurl::hw {

inline constexpr int kJointNodeCount = 18;  // nodes 1..16, 19 and 20
// Where a joint drive's entry is in DriveEmulatorOptions' arrays: nodes 1..16 at 0..15, the base
// travel (19) at 16, the base lateral (20) at 17. `node` must be a joint node.
int joint_slot(uint8_t node);

struct DriveJointLimits {
  double lower_rad = -kMaxJointPositionRad;
  double upper_rad = kMaxJointPositionRad;
  double max_velocity_rad_s = kMaxVelocityLimitRadS;
};

struct DriveEmulatorOptions {
  int64_t state_period_ns = 10'000'000;        // state reports every 10 ms
  int64_t heartbeat_timeout_ns = 100'000'000;  // stop 100 ms after the last heartbeat
  std::array<double, kJointNodeCount> initial_position_rad{};  // by joint_slot(node)
  std::array<DriveJointLimits, kJointNodeCount> limits{};      // by joint_slot(node)
  double gripper_initial_opening_m = 0.09;
};

class DriveEmulator {
 public:
  explicit DriveEmulator(const DriveEmulatorOptions& options = {});

  // One frame from the bus at time now_ns. Replies (faults) are queued for take_outgoing().
  // A frame that is not a valid protocol message is an error value (and, when it is addressed to
  // one of the drives, a bad-command fault report); the drives' state is unchanged by it, except
  // that any frame with the e-stop id stops them.
  Status handle(const CanFrame& frame, int64_t now_ns);
  // Advances the drives to now_ns: heartbeat timeout, motion toward the targets at the commanded
  // velocity limits, and the periodic state reports. now_ns must not go backwards.
  void tick(int64_t now_ns);
  std::vector<CanFrame> take_outgoing();

  // What the world's physics follows.
  std::array<double, kArmJointCount> arm_positions(Side side) const;
  std::array<double, kHeadJointCount> head_positions() const;  // pan, tilt
  double base_travel_m() const;
  double base_lateral_m() const;
  double joint_position(uint8_t node) const;
  std::optional<GripperCommand> gripper_command(Side side) const;  // latest accepted command
  // What the gripper drive reports (the world knows whether the jaws closed on cloth).
  void set_gripper_state(Side side, double opening_m, double force_n, bool holding);
  void set_joint_effort(uint8_t node, double effort_nm);

  bool enabled() const;  // a heartbeat was seen and has not timed out, no e-stop
  bool heartbeat_lost() const { return heartbeat_lost_; }
  bool estop_latched() const { return estop_latched_; }
  size_t bad_frames() const { return bad_frames_; }

  // The frames drives listen to (e-stop, reset, heartbeat, targets, gripper commands).
  static std::vector<CanFilter> listen_filters();

 private:
  struct Joint {
    double position_rad = 0;
    double target_rad = 0;
    double velocity_limit_rad_s = 0;
    double velocity_rad_s = 0;
    double effort_nm = 0;
  };
  struct GripperDrive {
    std::optional<GripperCommand> command;
    double opening_m = 0;
    double force_n = 0;
    bool holding = false;
  };

  void queue(const Message& message);
  void fault_all(FaultCode code, bool active);
  void hold_all();
  void latch_estop();
  void emit_states();
  uint8_t joint_status(const Joint& joint) const;
  Status handle_message(const Message& message, uint32_t frame_id, int64_t now_ns);

  DriveEmulatorOptions options_;
  std::array<Joint, kJointNodeCount> joints_;
  std::array<GripperDrive, 2> grippers_;
  std::optional<int64_t> last_heartbeat_ns_;
  std::optional<int64_t> last_tick_ns_;
  int64_t next_state_ns_ = 0;
  bool heartbeat_lost_ = false;
  bool estop_latched_ = false;
  size_t bad_frames_ = 0;
  std::vector<CanFrame> outgoing_;
};

// One step for a loop that owns its clock (the world's physics loop): handles every frame already
// received, ticks to now_ns, sends what the drives emitted. Never waits. Malformed frames are
// counted, not fatal; a transport failure is returned.
Status pump_drive_emulator(DriveEmulator& emulator, CanTransport& transport, int64_t now_ns);

// Runs the emulator on a transport by itself: waits for frames, pumps every tick_period_ms,
// until keep_running() is false (ok) or the transport fails (its error). Call
// transport.set_filters(DriveEmulator::listen_filters()) first where the bus is shared.
Status serve_drive_emulator(DriveEmulator& emulator, CanTransport& transport,
                            const std::function<int64_t()>& now_ns,
                            const std::function<bool()>& keep_running, int tick_period_ms = 2);

}  // namespace unfurl::hw
