#include "unfurl/hw/drive_emulator.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

#include "unfurl/core/strings.hpp"

namespace unfurl::hw {
namespace {

// Node ids whose command frames a drive answers with a bad-command fault when malformed.
std::optional<uint8_t> addressed_node(const CanFrame& frame) {
  if (frame.error || frame.extended) return std::nullopt;
  const uint8_t node = frame.id & 0x1F;
  const uint32_t base = frame.id & ~0x1Fu;
  if (base == kJointTargetBase && is_joint_node(node)) return node;
  if (base == kGripperCommandBase && is_gripper_node(node)) return node;
  return std::nullopt;
}

int gripper_index(uint8_t node) {
  return node == kLeftGripperNode ? 0 : 1;
}

}  // namespace

int joint_slot(uint8_t node) {
  assert(is_joint_node(node));
  if (node == kBaseTravelNode) return kJointNodeCount - 2;
  if (node == kBaseLateralNode) return kJointNodeCount - 1;
  return node - 1;
}

DriveEmulator::DriveEmulator(const DriveEmulatorOptions& options) : options_(options) {
  for (int i = 0; i < kJointNodeCount; ++i) {
    joints_[i].position_rad = options.initial_position_rad[i];
    joints_[i].target_rad = options.initial_position_rad[i];
  }
  for (auto& gripper : grippers_) gripper.opening_m = options.gripper_initial_opening_m;
}

bool DriveEmulator::enabled() const {
  return last_heartbeat_ns_.has_value() && !heartbeat_lost_ && !estop_latched_;
}

void DriveEmulator::queue(const Message& message) {
  auto frame = encode(message);
  // Everything the emulator sends is built from clamped state, so it always encodes.
  assert(frame);
  if (frame) outgoing_.push_back(*frame);
}

void DriveEmulator::fault_all(FaultCode code, bool active) {
  for (uint8_t node = 1; node <= kLastNode; ++node) queue(DriveFault{node, code, active, 0});
}

void DriveEmulator::hold_all() {
  for (Joint& joint : joints_) {
    joint.target_rad = joint.position_rad;
    joint.velocity_rad_s = 0;
  }
}

void DriveEmulator::latch_estop() {
  if (estop_latched_) return;
  estop_latched_ = true;
  hold_all();
  fault_all(FaultCode::estop, true);
}

Status DriveEmulator::handle(const CanFrame& frame, int64_t now_ns) {
  // A damaged e-stop still stops (can-protocol.md, Behaviour).
  if (!frame.error && !frame.extended && frame.id == kEStopId) latch_estop();
  auto message = decode(frame);
  if (!message) {
    ++bad_frames_;
    if (auto node = addressed_node(frame)) {
      queue(DriveFault{*node, FaultCode::bad_command, true, static_cast<uint16_t>(frame.id)});
      queue(DriveFault{*node, FaultCode::bad_command, false, static_cast<uint16_t>(frame.id)});
    }
    return message.error();
  }
  return handle_message(*message, frame.id, now_ns);
}

Status DriveEmulator::handle_message(const Message& message, uint32_t frame_id, int64_t now_ns) {
  if (std::holds_alternative<Heartbeat>(message)) {
    last_heartbeat_ns_ = now_ns;
    if (heartbeat_lost_) {
      heartbeat_lost_ = false;
      fault_all(FaultCode::heartbeat_lost, false);
    }
    return {};
  }
  if (std::holds_alternative<EStop>(message)) return {};  // latched above
  if (std::holds_alternative<EStopReset>(message)) {
    if (estop_latched_) {
      estop_latched_ = false;
      hold_all();
      fault_all(FaultCode::estop, false);
    }
    return {};
  }
  if (const auto* target = std::get_if<JointTarget>(&message)) {
    if (!enabled()) return {};  // stopped drives ignore targets; their state says why
    const DriveJointLimits& limits = options_.limits[joint_slot(target->node)];
    const auto refuse = [&](FaultCode code, const std::string& why) -> Status {
      queue(DriveFault{target->node, code, true, static_cast<uint16_t>(frame_id)});
      queue(DriveFault{target->node, code, false, static_cast<uint16_t>(frame_id)});
      return Error{cat(node_name(target->node), ": ", why)};
    };
    if (target->position_rad < limits.lower_rad || target->position_rad > limits.upper_rad)
      return refuse(FaultCode::over_position_limit,
                    cat("target ", target->position_rad, " rad outside [", limits.lower_rad, ", ",
                        limits.upper_rad, "]"));
    if (target->velocity_limit_rad_s > limits.max_velocity_rad_s)
      return refuse(FaultCode::over_velocity_limit,
                    cat("velocity limit ", target->velocity_limit_rad_s, " rad/s > ",
                        limits.max_velocity_rad_s));
    Joint& joint = joints_[joint_slot(target->node)];
    joint.target_rad = target->position_rad;
    joint.velocity_limit_rad_s = target->velocity_limit_rad_s;
    return {};
  }
  if (const auto* command = std::get_if<GripperCommand>(&message)) {
    if (!enabled()) return {};
    grippers_[gripper_index(command->node)].command = *command;
    return {};
  }
  return {};  // other drives' reports: not for us
}

uint8_t DriveEmulator::joint_status(const Joint& joint) const {
  uint8_t status = 0;
  if (enabled()) status |= kJointEnabled;
  if (std::fabs(joint.target_rad - joint.position_rad) < 0.5e-6) status |= kJointAtTarget;
  if (heartbeat_lost_ || estop_latched_) status |= kJointFaulted;
  if (estop_latched_) status |= kJointEStopLatched;
  return status;
}

void DriveEmulator::emit_states() {
  for (uint8_t node = 1; node <= kLastNode; ++node) {
    if (!is_joint_node(node)) continue;
    const Joint& joint = joints_[joint_slot(node)];
    queue(JointState{
        node, std::clamp(joint.position_rad, -kMaxJointPositionRad, kMaxJointPositionRad),
        std::clamp(joint.velocity_rad_s, -kMaxJointVelocityRadS, kMaxJointVelocityRadS),
        std::clamp(joint.effort_nm, -kMaxJointEffortNm, kMaxJointEffortNm), joint_status(joint)});
  }
  for (uint8_t node : {kLeftGripperNode, kRightGripperNode}) {
    const GripperDrive& gripper = grippers_[gripper_index(node)];
    uint8_t status = 0;
    if (gripper.holding) status |= kGripperHolding;
    if (gripper.command && gripper.command->action == GripperAction::close)
      status |= kGripperClosing;
    if (heartbeat_lost_ || estop_latched_) status |= kGripperFaulted;
    if (estop_latched_) status |= kGripperEStopLatched;
    queue(GripperState{node, std::clamp(gripper.opening_m, 0.0, kMaxGripperOpeningM),
                       std::clamp(gripper.force_n, 0.0, kMaxGripperForceN), status});
  }
}

void DriveEmulator::tick(int64_t now_ns) {
  if (!last_tick_ns_) {
    last_tick_ns_ = now_ns;
    next_state_ns_ = now_ns;
  }
  const int64_t dt_ns = std::max<int64_t>(0, now_ns - *last_tick_ns_);
  last_tick_ns_ = now_ns;
  if (last_heartbeat_ns_ && !heartbeat_lost_ &&
      now_ns - *last_heartbeat_ns_ > options_.heartbeat_timeout_ns) {
    heartbeat_lost_ = true;
    hold_all();
    fault_all(FaultCode::heartbeat_lost, true);
  }
  const double dt_s = static_cast<double>(dt_ns) * 1e-9;
  for (Joint& joint : joints_) {
    if (!enabled() || dt_ns == 0) {
      if (!enabled()) joint.velocity_rad_s = 0;
      continue;
    }
    const double error = joint.target_rad - joint.position_rad;
    const double step = std::min(std::fabs(error), joint.velocity_limit_rad_s * dt_s);
    const double signed_step = error < 0 ? -step : step;
    joint.position_rad += signed_step;
    // Land exactly on the target so "at target" holds without drift.
    if (step == std::fabs(error)) joint.position_rad = joint.target_rad;
    joint.velocity_rad_s = signed_step / dt_s;
  }
  if (now_ns >= next_state_ns_) {
    emit_states();
    next_state_ns_ += options_.state_period_ns;
    // After a long gap (a stalled world), report at the period from now, not in a burst.
    if (next_state_ns_ <= now_ns) next_state_ns_ = now_ns + options_.state_period_ns;
  }
}

std::vector<CanFrame> DriveEmulator::take_outgoing() {
  return std::exchange(outgoing_, {});
}

std::array<double, kArmJointCount> DriveEmulator::arm_positions(Side side) const {
  std::array<double, kArmJointCount> positions;
  for (int j = 0; j < kArmJointCount; ++j)
    positions[j] = joints_[joint_slot(arm_joint_node(side, j))].position_rad;
  return positions;
}

std::array<double, kHeadJointCount> DriveEmulator::head_positions() const {
  return {joints_[joint_slot(kHeadPanNode)].position_rad,
          joints_[joint_slot(kHeadTiltNode)].position_rad};
}

double DriveEmulator::base_travel_m() const {
  return joints_[joint_slot(kBaseTravelNode)].position_rad;
}

double DriveEmulator::base_lateral_m() const {
  return joints_[joint_slot(kBaseLateralNode)].position_rad;
}

double DriveEmulator::joint_position(uint8_t node) const {
  return joints_[joint_slot(node)].position_rad;
}

std::optional<GripperCommand> DriveEmulator::gripper_command(Side side) const {
  return grippers_[gripper_index(gripper_node(side))].command;
}

void DriveEmulator::set_gripper_state(Side side, double opening_m, double force_n, bool holding) {
  GripperDrive& gripper = grippers_[gripper_index(gripper_node(side))];
  gripper.opening_m = opening_m;
  gripper.force_n = force_n;
  gripper.holding = holding;
}

void DriveEmulator::set_joint_effort(uint8_t node, double effort_nm) {
  joints_[joint_slot(node)].effort_nm = effort_nm;
}

std::vector<CanFilter> DriveEmulator::listen_filters() {
  const uint32_t kinds = CAN_EFF_FLAG | CAN_RTR_FLAG;
  return {
      CanFilter{kEStopId, 0x7FE | kinds},             // 0x000, 0x001
      CanFilter{kHeartbeatId, CAN_SFF_MASK | kinds},  // 0x010
      CanFilter{kJointTargetBase, 0x7C0 | kinds},     // 0x100..0x13F
      CanFilter{kGripperCommandBase, 0x7E0 | kinds},  // 0x140..0x15F
  };
}

Status pump_drive_emulator(DriveEmulator& emulator, CanTransport& transport, int64_t now_ns) {
  while (true) {
    auto frame = transport.receive(0);
    if (!frame) return frame.error();
    if (!*frame) break;
    (void)emulator.handle(**frame, now_ns);  // malformed: counted, fault report queued
  }
  emulator.tick(now_ns);
  for (const CanFrame& out : emulator.take_outgoing())
    if (Status ok = transport.send(out); !ok) return ok;
  return {};
}

Status serve_drive_emulator(DriveEmulator& emulator, CanTransport& transport,
                            const std::function<int64_t()>& now_ns,
                            const std::function<bool()>& keep_running, int tick_period_ms) {
  if (Status ok = transport.set_filters(DriveEmulator::listen_filters()); !ok) return ok;
  const int64_t period_ns = int64_t{tick_period_ms} * 1'000'000;
  int64_t next_tick_ns = now_ns();
  while (keep_running()) {
    const int64_t wait_ns = next_tick_ns - now_ns();
    const int wait_ms = static_cast<int>(std::max<int64_t>(0, (wait_ns + 999'999) / 1'000'000));
    auto frame = transport.receive(wait_ms);
    if (!frame) return frame.error();
    if (*frame) (void)emulator.handle(**frame, now_ns());
    const int64_t now = now_ns();
    if (now >= next_tick_ns) {
      if (Status ok = pump_drive_emulator(emulator, transport, now); !ok) return ok;
      next_tick_ns = std::max(next_tick_ns + period_ns, now);
    }
  }
  return {};
}

}  // namespace unfurl::hw
