// The CAN protocol between unfurl and the PR2-class drives: node ids, frame ids, typed messages,
// encoder and decoder. firmware-config/can-protocol.md is the specification by example (frame
// table, payload layouts, scaling, units); this file and the document must agree (the tests
// check the document's example frames).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <variant>

#include "unfurl/core/result.hpp"
#include "unfurl/hw/can_frame.hpp"

namespace unfurl::hw {

enum class Side : uint8_t { left = 0, right = 1 };

inline constexpr int kArmJointCount = 7;
inline constexpr int kHeadJointCount = 2;
// Node ids (5 bits, 1..31; 0 is the broadcast/controller address).
inline constexpr uint8_t kLeftArmFirstNode = 1;   // joints 0..6 -> nodes 1..7
inline constexpr uint8_t kRightArmFirstNode = 8;  // joints 0..6 -> nodes 8..14
inline constexpr uint8_t kHeadPanNode = 15;
inline constexpr uint8_t kHeadTiltNode = 16;
inline constexpr uint8_t kLeftGripperNode = 17;
inline constexpr uint8_t kRightGripperNode = 18;
// The base's travel along its own x axis (metres where the joints have radians): the PR2 backs
// away from the table so that a held garment hangs clear of it (docs/ARCHITECTURE.md).
inline constexpr uint8_t kBaseTravelNode = 19;
// ... and sideways along its own y axis, to lay a long garment over the table's side edge.
inline constexpr uint8_t kBaseLateralNode = 20;
inline constexpr uint8_t kLastNode = 20;

uint8_t arm_joint_node(Side side, int joint);  // joint in 0..6
uint8_t gripper_node(Side side);
bool is_joint_node(uint8_t node);    // arms, head and base: 1..16, 19, 20
bool is_gripper_node(uint8_t node);  // 17, 18
// "left arm joint 3", "head tilt", "right gripper", "node 25 (unassigned)".
std::string node_name(uint8_t node);

// Frame ids (11-bit standard frames; lower id = higher bus priority).
inline constexpr uint32_t kEStopId = 0x000;
inline constexpr uint32_t kEStopResetId = 0x001;
inline constexpr uint32_t kHeartbeatId = 0x010;
inline constexpr uint32_t kDriveFaultBase = 0x080;      // + node
inline constexpr uint32_t kJointTargetBase = 0x100;     // + node
inline constexpr uint32_t kGripperCommandBase = 0x140;  // + node
inline constexpr uint32_t kJointStateBase = 0x180;      // + node
inline constexpr uint32_t kGripperStateBase = 0x1C0;    // + node
inline constexpr uint8_t kEStopResetKey = 0xA5;

// Ranges the decoder accepts (and the encoder refuses beyond).
inline constexpr double kMaxJointPositionRad = 100.0;  // continuous joints may wind a few turns
inline constexpr double kMaxVelocityLimitRadS = 65.535;
inline constexpr double kMaxJointVelocityRadS = 32.767;
inline constexpr double kMaxJointEffortNm = 40.94;
inline constexpr double kMaxGripperForceN = 500.0;
inline constexpr double kMaxGripperOpeningM = 0.2;

// Status bits in a joint state report.
inline constexpr uint8_t kJointEnabled = 0x1;   // heartbeat seen, following targets
inline constexpr uint8_t kJointAtTarget = 0x2;  // within one position quantum of the target
inline constexpr uint8_t kJointFaulted = 0x4;   // a fault is active (see DriveFault)
inline constexpr uint8_t kJointEStopLatched = 0x8;

// Controller -> drive: move toward position_rad at most velocity_limit_rad_s.
struct JointTarget {
  uint8_t node = 0;
  double position_rad = 0;
  double velocity_limit_rad_s = 0;
  uint8_t sequence = 0;
  bool operator==(const JointTarget&) const = default;
};

// Drive -> controller, at the drive's state rate.
struct JointState {
  uint8_t node = 0;
  double position_rad = 0;
  double velocity_rad_s = 0;
  double effort_nm = 0;
  uint8_t status = 0;  // kJoint* bits
  bool operator==(const JointState&) const = default;
};

enum class GripperAction : uint8_t { open = 0, close = 1 };

// Controller -> gripper drive. force_n is the closing force limit (ignored for open).
struct GripperCommand {
  uint8_t node = 0;
  GripperAction action = GripperAction::open;
  double force_n = 0;
  uint8_t sequence = 0;
  bool operator==(const GripperCommand&) const = default;
};

inline constexpr uint8_t kGripperHolding = 0x1;  // closed on something (stopped before closing)
inline constexpr uint8_t kGripperClosing = 0x2;  // last command was close
inline constexpr uint8_t kGripperFaulted = 0x4;
inline constexpr uint8_t kGripperEStopLatched = 0x8;

struct GripperState {
  uint8_t node = 0;
  double opening_m = 0;  // distance between the fingertips
  double force_n = 0;    // measured grip force
  uint8_t status = 0;    // kGripper* bits
  bool holding() const { return status & kGripperHolding; }
  bool operator==(const GripperState&) const = default;
};

// Controller -> all drives at a fixed period; drives stop when it stops (heartbeat timeout).
struct Heartbeat {
  uint32_t counter = 0;
  bool operator==(const Heartbeat&) const = default;
};

enum class EStopSource : uint8_t { controller = 0, operator_button = 1, watchdog = 2 };

// Anyone -> all drives: stop now and stay stopped until an EStopReset.
struct EStop {
  EStopSource source = EStopSource::controller;
  bool operator==(const EStop&) const = default;
};

struct EStopReset {
  bool operator==(const EStopReset&) const = default;
};

enum class FaultCode : uint8_t {
  heartbeat_lost = 1,
  estop = 2,
  over_position_limit = 3,
  over_velocity_limit = 4,
  over_temperature = 5,
  encoder = 6,
  bad_command = 7,
};
std::string fault_name(FaultCode code);

// Drive -> controller when a fault is raised (active) or cleared.
struct DriveFault {
  uint8_t node = 0;
  FaultCode code = FaultCode::heartbeat_lost;
  bool active = true;
  uint16_t detail = 0;  // over-limit and bad command: the refused frame's id
  bool operator==(const DriveFault&) const = default;
};

using Message = std::variant<JointTarget, JointState, GripperCommand, GripperState, Heartbeat,
                             EStop, EStopReset, DriveFault>;

// A message whose values cannot be represented (NaN, beyond the scaled range, wrong node kind)
// is refused with the field and value named; values are rounded to the nearest quantum.
Result<CanFrame> encode(const Message& message);
// Any frame: wrong length, unknown id, reserved bits, out-of-range fields, FD/remote/extended
// frames on this standard-id protocol -> an error naming the id, field and value.
Result<Message> decode(const CanFrame& frame);

std::string describe(const Message& message);

}  // namespace unfurl::hw
