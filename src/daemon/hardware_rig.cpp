#include "unfurl/daemon/hardware_rig.hpp"

#include <chrono>
#include <cmath>
#include <thread>

#include "unfurl/core/strings.hpp"
#include "unfurl/hw/camera_stream.hpp"
#include "unfurl/hw/loopback_transport.hpp"
#include "unfurl/hw/socketcan_transport.hpp"

namespace unfurl::daemon {
namespace {

// Continuous joints (no limits in the model) get the protocol's range, short of its edge.
hw::JointLimits limits_of(const robot::Joint& joint) {
  hw::JointLimits limits;
  const double wide = hw::kMaxJointPositionRad - 1.0;
  limits.lower_rad = joint.limited() ? joint.lower_rad : -wide;
  limits.upper_rad = joint.limited() ? joint.upper_rad : wide;
  if (joint.velocity_rad_s > 0) limits.max_velocity_rad_s = joint.velocity_rad_s;
  return limits;
}

std::vector<hw::JointLimits> arm_limits(const robot::ArmModel& arm) {
  std::vector<hw::JointLimits> out;
  for (const auto& joint : arm.joints) out.push_back(limits_of(joint));
  return out;
}

std::string shown(const Status& status) {
  return status ? std::string("ok") : status.error().message;
}

}  // namespace

Result<std::unique_ptr<HardwareRig>> HardwareRig::connect(const DaemonConfig& config,
                                                          const robot::RobotModel& robot) {
  std::unique_ptr<hw::CanTransport> transport;
  if (config.can_transport == CanTransportKind::loopback) {
    auto loopback = hw::LoopbackTransport::connect(config.can_loopback_socket);
    if (!loopback) return Error{cat("CAN transport: ", loopback.error().message)};
    transport = std::move(*loopback);
  } else {
    auto socketcan = hw::SocketCanTransport::open(config.can_interface);
    if (!socketcan) return Error{cat("CAN transport: ", socketcan.error().message)};
    transport = std::move(*socketcan);
  }
  auto camera = hw::CameraStreamReceiver::connect(config.camera_socket);
  if (!camera) return Error{cat("camera: ", camera.error().message)};

  std::unique_ptr<HardwareRig> rig(new HardwareRig());
  rig->bus_ = std::make_unique<hw::CanBus>(std::move(transport),
                                           hw::CanBusOptions{10, config.can_state_deadline_ms});
  hw::CanBus& bus = *rig->bus_;
  rig->left_arm_ =
      std::make_unique<hw::CanArm>(bus, "left arm", hw::CanArm::arm_nodes(hw::Side::left),
                                   arm_limits(robot.arm(robot::Side::left)));
  rig->right_arm_ =
      std::make_unique<hw::CanArm>(bus, "right arm", hw::CanArm::arm_nodes(hw::Side::right),
                                   arm_limits(robot.arm(robot::Side::right)));
  rig->head_ = std::make_unique<hw::CanArm>(
      bus, "head", hw::CanArm::head_nodes(),
      std::vector<hw::JointLimits>{limits_of(robot.head.pan), limits_of(robot.head.tilt)});
  std::vector<hw::JointLimits> base_limits;
  for (const auto& range : {robot.base_travel_limits_m, robot.base_lateral_limits_m}) {
    hw::JointLimits limits;
    limits.lower_rad = range[0];
    limits.upper_rad = range[1];
    limits.max_velocity_rad_s = robot.base_travel_speed_m_s;
    base_limits.push_back(limits);
  }
  rig->base_ =
      std::make_unique<hw::CanArm>(bus, "base", hw::CanArm::base_nodes(), std::move(base_limits));
  rig->left_gripper_ = std::make_unique<hw::CanGripper>(bus, "left gripper", hw::kLeftGripperNode);
  rig->right_gripper_ =
      std::make_unique<hw::CanGripper>(bus, "right gripper", hw::kRightGripperNode);
  rig->camera_ = std::make_unique<hw::StreamStereoCamera>("head camera", std::move(*camera),
                                                          config.camera_stale_after_ms);
  return rig;
}

HardwareRig::~HardwareRig() {
  shut_down();
}

Status HardwareRig::bring_up(int timeout_ms) {
  if (auto s = bus_->start(); !s) return Error{cat("CAN bus: ", s.error().message)};
  hw::Hardware* devices[] = {left_arm_.get(),     right_arm_.get(),     head_.get(),  base_.get(),
                             left_gripper_.get(), right_gripper_.get(), camera_.get()};
  for (hw::Hardware* device : devices) {
    if (auto s = device->configure(); !s) return s;
    if (auto s = device->activate(); !s) return s;
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  while (true) {
    const bool arms = left_arm_->joint_states().ok() && right_arm_->joint_states().ok() &&
                      head_->joint_states().ok() && base_->joint_states().ok();
    const bool grippers = left_gripper_->state().ok() && right_gripper_->state().ok();
    const bool frame = camera_->latest_frame().ok();
    if (arms && grippers && frame) return {};
    if (std::chrono::steady_clock::now() >= deadline) {
      std::string missing;
      if (!arms) missing += " joint state reports;";
      if (!grippers) missing += " gripper reports;";
      if (!frame) missing += " a camera frame;";
      return Error{cat("hardware not up after ", timeout_ms, " ms: no", missing, " CAN ",
                       shown(bus_->bus_health()), ", camera ", shown(camera_->health()))};
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

Status HardwareRig::park(const std::array<std::array<double, 7>, 2>& park_rad, int timeout_ms,
                         const std::function<void()>& check_in) {
  const std::vector<double> velocity(hw::kArmJointCount, 0.5);
  for (hw::Side side : {hw::Side::left, hw::Side::right}) {
    const auto& target = park_rad[static_cast<int>(side)];
    if (auto s = arm(side).set_joint_targets(target, velocity); !s) {
      return Error{cat("park: ", s.error().message)};
    }
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  while (true) {
    // The joints still away from the park pose, as an operator would look them up.
    std::string away;
    for (hw::Side side : {hw::Side::left, hw::Side::right}) {
      auto state = arm(side).joint_states();
      if (!state) return Error{cat("park: ", state.error().message)};
      for (int j = 0; j < hw::kArmJointCount; ++j) {
        const double target_rad = park_rad[static_cast<int>(side)][j];
        const double at_rad = state->joints[j].position_rad;
        if (std::abs(at_rad - target_rad) < 1e-2) continue;
        away += cat(away.empty() ? "" : ", ", side == hw::Side::left ? "left" : "right", " joint ",
                    j, " at ", std::round(at_rad * 1000) / 1000, " rad (park ", target_rad, ")");
      }
    }
    if (away.empty()) return {};
    if (std::chrono::steady_clock::now() >= deadline) {
      return Error{
          cat("park: the arms did not reach the park pose within ", timeout_ms, " ms: ", away)};
    }
    if (check_in) check_in();
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

void HardwareRig::shut_down() {
  hw::Hardware* devices[] = {camera_.get(), right_gripper_.get(), left_gripper_.get(), base_.get(),
                             head_.get(),   right_arm_.get(),     left_arm_.get()};
  for (hw::Hardware* device : devices) {
    if (device && device->lifecycle_state() == hw::LifecycleState::active) {
      (void)device->deactivate();
    }
  }
  if (bus_) bus_->stop();
}

nlohmann::json HardwareRig::health() const {
  nlohmann::json devices = nlohmann::json::object();
  const hw::Hardware* all[] = {left_arm_.get(),     right_arm_.get(),     head_.get(),
                               left_gripper_.get(), right_gripper_.get(), camera_.get()};
  for (const hw::Hardware* device : all) devices[device->name()] = shown(device->health());
  return {
      {"can",
       {{"transport", bus_->transport_name()},
        {"health", shown(bus_->bus_health())},
        {"heartbeats", bus_->heartbeats_sent()},
        {"malformed_frames", bus_->malformed_frames()}}},
      {"camera", {{"health", shown(camera_->health())}, {"frames", camera_->frames_received()}}},
      {"devices", devices}};
}

}  // namespace unfurl::daemon
