#include "unfurl/hw/can_protocol.hpp"

#include <cmath>
#include <cstdio>

#include "unfurl/core/strings.hpp"

namespace unfurl::hw {
namespace {

// Payload scaling (firmware-config/can-protocol.md): integers count these quanta. Decoding
// divides by the inverse so that decimal values round-trip exactly (500000 / 1e6 == 0.5).
constexpr double kPositionPerRad = 1e6;   // 1 µrad
constexpr double kVelocityPerRadS = 1e3;  // 1 mrad/s
constexpr double kEffortPerNm = 50;       // 0.02 N·m
constexpr double kForcePerN = 10;         // 0.1 N
constexpr double kOpeningPerM = 1e5;      // 10 µm
constexpr int kEffortBits = 12;

constexpr uint8_t kJointTargetLen = 8, kJointStateLen = 8, kGripperCommandLen = 4,
                  kGripperStateLen = 6, kHeartbeatLen = 4, kEStopLen = 1, kEStopResetLen = 1,
                  kDriveFaultLen = 4;

std::string hex_id(uint32_t id) {
  char text[16];
  std::snprintf(text, sizeof text, "0x%03X", id);
  return text;
}

// Little-endian field access.
void put_u16(CanFrame& f, int at, uint16_t v) {
  f.data[at] = v & 0xFF;
  f.data[at + 1] = v >> 8;
}
void put_u32(CanFrame& f, int at, uint32_t v) {
  for (int i = 0; i < 4; ++i) f.data[at + i] = (v >> (8 * i)) & 0xFF;
}
uint16_t get_u16(const CanFrame& f, int at) {
  return static_cast<uint16_t>(f.data[at] | f.data[at + 1] << 8);
}
uint32_t get_u32(const CanFrame& f, int at) {
  uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= static_cast<uint32_t>(f.data[at + i]) << (8 * i);
  return v;
}

// value * scale rounded, if finite and |value| <= max_abs (and >= 0 when unsigned).
Result<int64_t> quantize(const char* message, const char* field, double value, double scale,
                         double min, double max) {
  if (!std::isfinite(value)) return Error{cat(message, ": ", field, ": not finite, got ", value)};
  if (value < min || value > max)
    return Error{cat(message, ": ", field, ": ", value, " outside [", min, ", ", max, "]")};
  return static_cast<int64_t>(std::llround(value * scale));
}

CanFrame standard(uint32_t id, uint8_t len) {
  CanFrame frame;
  frame.id = id;
  frame.len = len;
  return frame;
}

Status check_node(const char* message, uint8_t node, bool want_joint) {
  if (want_joint ? is_joint_node(node) : is_gripper_node(node)) return {};
  return Error{cat(message, ": node ", int(node), " (", node_name(node), ") is not a ",
                   want_joint ? "joint" : "gripper", " node")};
}

struct Encoder {
  Result<CanFrame> operator()(const JointTarget& m) const {
    if (Status ok = check_node("joint target", m.node, true); !ok) return ok.error();
    auto position = quantize("joint target", "position_rad", m.position_rad, kPositionPerRad,
                             -kMaxJointPositionRad, kMaxJointPositionRad);
    if (!position) return position.error();
    auto velocity = quantize("joint target", "velocity_limit_rad_s", m.velocity_limit_rad_s,
                             kVelocityPerRadS, 0, kMaxVelocityLimitRadS);
    if (!velocity) return velocity.error();
    CanFrame f = standard(kJointTargetBase + m.node, kJointTargetLen);
    put_u32(f, 0, static_cast<uint32_t>(static_cast<int32_t>(*position)));
    put_u16(f, 4, static_cast<uint16_t>(*velocity));
    f.data[6] = m.sequence;
    f.data[7] = 0;
    return f;
  }
  Result<CanFrame> operator()(const JointState& m) const {
    if (Status ok = check_node("joint state", m.node, true); !ok) return ok.error();
    auto position = quantize("joint state", "position_rad", m.position_rad, kPositionPerRad,
                             -kMaxJointPositionRad, kMaxJointPositionRad);
    if (!position) return position.error();
    auto velocity = quantize("joint state", "velocity_rad_s", m.velocity_rad_s, kVelocityPerRadS,
                             -kMaxJointVelocityRadS, kMaxJointVelocityRadS);
    if (!velocity) return velocity.error();
    auto effort = quantize("joint state", "effort_nm", m.effort_nm, kEffortPerNm,
                           -kMaxJointEffortNm, kMaxJointEffortNm);
    if (!effort) return effort.error();
    if (m.status & 0xF0)
      return Error{cat("joint state: status: reserved bits set in 0x", std::hex, int(m.status))};
    CanFrame f = standard(kJointStateBase + m.node, kJointStateLen);
    put_u32(f, 0, static_cast<uint32_t>(static_cast<int32_t>(*position)));
    put_u16(f, 4, static_cast<uint16_t>(static_cast<int16_t>(*velocity)));
    const uint16_t effort_bits = static_cast<uint16_t>(*effort) & ((1u << kEffortBits) - 1);
    put_u16(f, 6, static_cast<uint16_t>(effort_bits | m.status << kEffortBits));
    return f;
  }
  Result<CanFrame> operator()(const GripperCommand& m) const {
    if (Status ok = check_node("gripper command", m.node, false); !ok) return ok.error();
    if (m.action != GripperAction::open && m.action != GripperAction::close)
      return Error{cat("gripper command: action: unknown value ", int(m.action))};
    auto force =
        quantize("gripper command", "force_n", m.force_n, kForcePerN, 0, kMaxGripperForceN);
    if (!force) return force.error();
    CanFrame f = standard(kGripperCommandBase + m.node, kGripperCommandLen);
    f.data[0] = static_cast<uint8_t>(m.action);
    f.data[1] = m.sequence;
    put_u16(f, 2, static_cast<uint16_t>(*force));
    return f;
  }
  Result<CanFrame> operator()(const GripperState& m) const {
    if (Status ok = check_node("gripper state", m.node, false); !ok) return ok.error();
    auto opening =
        quantize("gripper state", "opening_m", m.opening_m, kOpeningPerM, 0, kMaxGripperOpeningM);
    if (!opening) return opening.error();
    auto force = quantize("gripper state", "force_n", m.force_n, kForcePerN, 0, kMaxGripperForceN);
    if (!force) return force.error();
    if (m.status & 0xF0)
      return Error{cat("gripper state: status: reserved bits set in 0x", std::hex, int(m.status))};
    CanFrame f = standard(kGripperStateBase + m.node, kGripperStateLen);
    put_u16(f, 0, static_cast<uint16_t>(*opening));
    put_u16(f, 2, static_cast<uint16_t>(*force));
    f.data[4] = m.status;
    f.data[5] = 0;
    return f;
  }
  Result<CanFrame> operator()(const Heartbeat& m) const {
    CanFrame f = standard(kHeartbeatId, kHeartbeatLen);
    put_u32(f, 0, m.counter);
    return f;
  }
  Result<CanFrame> operator()(const EStop& m) const {
    if (static_cast<uint8_t>(m.source) > static_cast<uint8_t>(EStopSource::watchdog))
      return Error{cat("e-stop: source: unknown value ", int(m.source))};
    CanFrame f = standard(kEStopId, kEStopLen);
    f.data[0] = static_cast<uint8_t>(m.source);
    return f;
  }
  Result<CanFrame> operator()(const EStopReset&) const {
    CanFrame f = standard(kEStopResetId, kEStopResetLen);
    f.data[0] = kEStopResetKey;
    return f;
  }
  Result<CanFrame> operator()(const DriveFault& m) const {
    if (m.node < 1 || m.node > kLastNode)
      return Error{cat("drive fault: node ", int(m.node), " is not a drive node")};
    if (fault_name(m.code).starts_with("unknown"))
      return Error{cat("drive fault: code: unknown value ", int(m.code))};
    CanFrame f = standard(kDriveFaultBase + m.node, kDriveFaultLen);
    f.data[0] = static_cast<uint8_t>(m.code);
    f.data[1] = m.active ? 1 : 0;
    put_u16(f, 2, m.detail);
    return f;
  }
};

// Decoding ------------------------------------------------------------------------------------

struct Decoding {
  const CanFrame& frame;
  std::string what;  // "frame 0x183 (joint state, left arm joint 2)"

  Error fail(const std::string& why) const { return Error{cat(what, ": ", why)}; }
  Status expect_len(uint8_t len) const {
    if (frame.len < len)
      return fail(cat("truncated: ", int(frame.len), " bytes, expected ", int(len)));
    if (frame.len > len)
      return fail(cat("too long: ", int(frame.len), " bytes, expected ", int(len)));
    return {};
  }
  Status expect_zero(int at, const char* field) const {
    if (frame.data[at] == 0) return {};
    return fail(cat(field, " (byte ", at, "): must be 0, got ", int(frame.data[at])));
  }
  Result<double> ranged(const char* field, int64_t raw, double per_unit, double max_abs) const {
    const double value = static_cast<double>(raw) / per_unit;
    if (std::fabs(value) > max_abs)
      return fail(cat(field, ": ", value, " outside [", -max_abs, ", ", max_abs, "]"));
    return value;
  }
};

Result<Message> decode_payload(const Decoding& d, uint32_t id) {
  const CanFrame& f = d.frame;
  auto length_ok = [&](uint8_t len) { return d.expect_len(len); };
  if (id == kEStopId) {
    if (Status ok = length_ok(kEStopLen); !ok) return ok.error();
    if (f.data[0] > static_cast<uint8_t>(EStopSource::watchdog))
      return d.fail(cat("source: unknown value ", int(f.data[0])));
    return Message{EStop{static_cast<EStopSource>(f.data[0])}};
  }
  if (id == kEStopResetId) {
    if (Status ok = length_ok(kEStopResetLen); !ok) return ok.error();
    if (f.data[0] != kEStopResetKey)
      return d.fail(cat("key: expected ", int(kEStopResetKey), ", got ", int(f.data[0])));
    return Message{EStopReset{}};
  }
  if (id == kHeartbeatId) {
    if (Status ok = length_ok(kHeartbeatLen); !ok) return ok.error();
    return Message{Heartbeat{get_u32(f, 0)}};
  }
  const uint8_t node = id & 0x1F;
  const uint32_t base = id & ~0x1Fu;
  if (base == kDriveFaultBase && node >= 1 && node <= kLastNode) {
    if (Status ok = length_ok(kDriveFaultLen); !ok) return ok.error();
    const auto code = static_cast<FaultCode>(f.data[0]);
    if (fault_name(code).starts_with("unknown"))
      return d.fail(cat("code: unknown value ", int(f.data[0])));
    if (f.data[1] > 1) return d.fail(cat("active: must be 0 or 1, got ", int(f.data[1])));
    return Message{DriveFault{node, code, f.data[1] == 1, get_u16(f, 2)}};
  }
  if ((base == kJointTargetBase || base == kJointStateBase) && is_joint_node(node)) {
    if (Status ok = length_ok(8); !ok) return ok.error();
    auto position = d.ranged("position_rad", static_cast<int32_t>(get_u32(f, 0)), kPositionPerRad,
                             kMaxJointPositionRad);
    if (!position) return position.error();
    if (base == kJointTargetBase) {
      if (Status ok = d.expect_zero(7, "reserved"); !ok) return ok.error();
      return Message{JointTarget{node, *position, get_u16(f, 4) / kVelocityPerRadS, f.data[6]}};
    }
    auto velocity = d.ranged("velocity_rad_s", static_cast<int16_t>(get_u16(f, 4)),
                             kVelocityPerRadS, kMaxJointVelocityRadS);
    if (!velocity) return velocity.error();
    const uint16_t packed = get_u16(f, 6);
    // Sign-extend the 12-bit effort field.
    const int effort_raw = static_cast<int>(packed & 0xFFF) - ((packed & 0x800) ? 0x1000 : 0);
    auto effort = d.ranged("effort_nm", effort_raw, kEffortPerNm, kMaxJointEffortNm);
    if (!effort) return effort.error();
    return Message{JointState{node, *position, *velocity, *effort,
                              static_cast<uint8_t>(packed >> kEffortBits)}};
  }
  if (base == kGripperCommandBase && is_gripper_node(node)) {
    if (Status ok = length_ok(kGripperCommandLen); !ok) return ok.error();
    if (f.data[0] > 1)
      return d.fail(cat("action: must be 0 (open) or 1 (close), got ", int(f.data[0])));
    auto force = d.ranged("force_n", get_u16(f, 2), kForcePerN, kMaxGripperForceN);
    if (!force) return force.error();
    return Message{GripperCommand{node, static_cast<GripperAction>(f.data[0]), *force, f.data[1]}};
  }
  if (base == kGripperStateBase && is_gripper_node(node)) {
    if (Status ok = length_ok(kGripperStateLen); !ok) return ok.error();
    auto opening = d.ranged("opening_m", get_u16(f, 0), kOpeningPerM, kMaxGripperOpeningM);
    if (!opening) return opening.error();
    auto force = d.ranged("force_n", get_u16(f, 2), kForcePerN, kMaxGripperForceN);
    if (!force) return force.error();
    if (f.data[4] & 0xF0) return d.fail(cat("status: reserved bits set in ", int(f.data[4])));
    if (Status ok = d.expect_zero(5, "reserved"); !ok) return ok.error();
    return Message{GripperState{node, *opening, *force, f.data[4]}};
  }
  return d.fail("unknown id (not in firmware-config/can-protocol.md's frame table)");
}

std::string message_kind(uint32_t id) {
  if (id == kEStopId) return "e-stop";
  if (id == kEStopResetId) return "e-stop reset";
  if (id == kHeartbeatId) return "heartbeat";
  const uint8_t node = id & 0x1F;
  switch (id & ~0x1Fu) {
    case kDriveFaultBase:
      return cat("drive fault, ", node_name(node));
    case kJointTargetBase:
      return cat("joint target, ", node_name(node));
    case kGripperCommandBase:
      return cat("gripper command, ", node_name(node));
    case kJointStateBase:
      return cat("joint state, ", node_name(node));
    case kGripperStateBase:
      return cat("gripper state, ", node_name(node));
    default:
      return "unassigned";
  }
}

}  // namespace

uint8_t arm_joint_node(Side side, int joint) {
  assert(joint >= 0 && joint < kArmJointCount);
  return static_cast<uint8_t>((side == Side::left ? kLeftArmFirstNode : kRightArmFirstNode) +
                              joint);
}

uint8_t gripper_node(Side side) {
  return side == Side::left ? kLeftGripperNode : kRightGripperNode;
}

bool is_joint_node(uint8_t node) {
  return (node >= kLeftArmFirstNode && node <= kHeadTiltNode) || node == kBaseTravelNode ||
         node == kBaseLateralNode;
}

bool is_gripper_node(uint8_t node) {
  return node == kLeftGripperNode || node == kRightGripperNode;
}

std::string node_name(uint8_t node) {
  if (node >= kLeftArmFirstNode && node < kRightArmFirstNode)
    return cat("left arm joint ", node - kLeftArmFirstNode);
  if (node >= kRightArmFirstNode && node < kHeadPanNode)
    return cat("right arm joint ", node - kRightArmFirstNode);
  if (node == kHeadPanNode) return "head pan";
  if (node == kHeadTiltNode) return "head tilt";
  if (node == kLeftGripperNode) return "left gripper";
  if (node == kRightGripperNode) return "right gripper";
  if (node == kBaseTravelNode) return "base travel";
  if (node == kBaseLateralNode) return "base lateral";
  return cat("node ", int(node), " (unassigned)");
}

std::string fault_name(FaultCode code) {
  switch (code) {
    case FaultCode::heartbeat_lost:
      return "heartbeat lost";
    case FaultCode::estop:
      return "e-stop";
    case FaultCode::over_position_limit:
      return "over position limit";
    case FaultCode::over_velocity_limit:
      return "over velocity limit";
    case FaultCode::over_temperature:
      return "over temperature";
    case FaultCode::encoder:
      return "encoder";
    case FaultCode::bad_command:
      return "bad command";
  }
  return cat("unknown fault code ", int(code));
}

Result<CanFrame> encode(const Message& message) {
  return std::visit(Encoder{}, message);
}

Result<Message> decode(const CanFrame& frame) {
  const std::string id_text = frame.extended ? cat("extended id ", frame.id) : hex_id(frame.id);
  if (frame.error) return Error{cat("error frame ", hex_id(frame.id), ": not a protocol message")};
  if (frame.extended)
    return Error{cat("frame ", id_text, ": the drive protocol uses standard ids only")};
  const Decoding d{frame, cat("frame ", id_text, " (", message_kind(frame.id), ")")};
  if (frame.remote) return d.fail("remote frames are not used by the drive protocol");
  if (frame.fd) return d.fail("FD frames are not used by the drive protocol");
  if (frame.len > CAN_MAX_DLEN) return d.fail(cat("len ", int(frame.len), " > 8"));
  return decode_payload(d, frame.id);
}

std::string describe(const Message& message) {
  struct Describer {
    std::string operator()(const JointTarget& m) const {
      return cat("joint target ", node_name(m.node), ": ", m.position_rad,
                 " rad at <= ", m.velocity_limit_rad_s, " rad/s (seq ", int(m.sequence), ")");
    }
    std::string operator()(const JointState& m) const {
      return cat("joint state ", node_name(m.node), ": ", m.position_rad, " rad, ",
                 m.velocity_rad_s, " rad/s, ", m.effort_nm, " N·m, status ", int(m.status));
    }
    std::string operator()(const GripperCommand& m) const {
      return cat("gripper command ", node_name(m.node), ": ",
                 m.action == GripperAction::open ? "open" : "close", " ", m.force_n, " N");
    }
    std::string operator()(const GripperState& m) const {
      return cat("gripper state ", node_name(m.node), ": ", m.opening_m, " m, ", m.force_n,
                 " N, status ", int(m.status));
    }
    std::string operator()(const Heartbeat& m) const { return cat("heartbeat ", m.counter); }
    std::string operator()(const EStop& m) const {
      return cat("e-stop (source ", int(m.source), ")");
    }
    std::string operator()(const EStopReset&) const { return "e-stop reset"; }
    std::string operator()(const DriveFault& m) const {
      return cat("drive fault ", node_name(m.node), ": ", fault_name(m.code),
                 m.active ? " raised" : " cleared", " (detail ", m.detail, ")");
    }
  };
  return std::visit(Describer{}, message);
}

}  // namespace unfurl::hw
