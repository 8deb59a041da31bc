// The robot as unfurld drives it: the CAN bus (loopback socket to the world, or SocketCAN), both
// arms, the head, the base's travel, both grippers and the head's stereo camera, with joint limits
// from the robot model. bring_up() returns once the drives report and the first camera pair has
// arrived — the condition for READY=1.
#pragma once

#include <array>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>

#include "unfurl/core/result.hpp"
#include "unfurl/daemon/daemon_config.hpp"
#include "unfurl/hw/can_arm.hpp"
#include "unfurl/hw/can_bus.hpp"
#include "unfurl/hw/can_gripper.hpp"
#include "unfurl/hw/stream_stereo_camera.hpp"
#include "unfurl/robot/robot_model.hpp"

namespace unfurl::daemon {

class HardwareRig {
 public:
  // Connects the CAN transport and the camera stream (nothing moves).
  static Result<std::unique_ptr<HardwareRig>> connect(const DaemonConfig& config,
                                                      const robot::RobotModel& robot);
  ~HardwareRig();

  // Starts the bus, activates every device, and waits up to timeout_ms for a state report from
  // every arm, head and base joint and a first camera pair.
  Status bring_up(int timeout_ms);
  // Both arms to `park_rad` ([left, right]); waits until at target (1e-2 rad) or timeout_ms.
  // check_in is called while waiting (watchdog).
  Status park(const std::array<std::array<double, 7>, 2>& park_rad, int timeout_ms,
              const std::function<void()>& check_in);
  // Deactivates every device and stops the bus.
  void shut_down();

  hw::CanBus& bus() { return *bus_; }
  hw::CanArm& arm(hw::Side side) { return side == hw::Side::left ? *left_arm_ : *right_arm_; }
  hw::CanArm& head() { return *head_; }
  hw::CanArm& base() { return *base_; }  // one joint: the base's travel (metres)
  hw::CanGripper& gripper(hw::Side side) {
    return side == hw::Side::left ? *left_gripper_ : *right_gripper_;
  }
  hw::StreamStereoCamera& camera() { return *camera_; }

  // {"can":{"transport":..., "health":"ok"|msg, "heartbeats":N}, "camera":{...}, "devices":{...}}
  nlohmann::json health() const;

 private:
  HardwareRig() = default;
  std::unique_ptr<hw::CanBus> bus_;
  std::unique_ptr<hw::CanArm> left_arm_, right_arm_, head_, base_;
  std::unique_ptr<hw::CanGripper> left_gripper_, right_gripper_;
  std::unique_ptr<hw::StreamStereoCamera> camera_;
};

}  // namespace unfurl::daemon
