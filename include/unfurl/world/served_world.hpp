// The world as the daemon meets it (issue #3 §3): its own process on the far side of the
// loopback transports. The drive emulator answers the CAN protocol on the bus socket, the
// grippers follow the forward kinematics of the emulated arm joints, a gripper command closes
// or opens the jaws on the cloth, and the head cameras' frames go out on the camera socket. The
// ground truth goes to its own file, never to the bus or the camera.
//
// Example usage (what `unfurl-world serve` does):
//   auto world = ServedWorld::create(garment, robot, calibration.stereo, seed, options);
//   world->run([&] { return !stop_requested; });
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <string>

#include "unfurl/core/result.hpp"
#include "unfurl/robot/robot_model.hpp"
#include "unfurl/vision/camera_model.hpp"
#include "unfurl/world/world_garment.hpp"

namespace unfurl::world {

struct ServeOptions {
  std::string bus_path;     // UNIX SOCK_SEQPACKET socket: CAN frames
  std::string camera_path;  // UNIX stream socket: stereo frames
  std::string truth_path;   // ground truth JSON, rewritten atomically when it changes; may be ""
  double camera_rate_hz = 10;
  // Imperfect grasps (seeded): the jaws land off the commanded point by a Gaussian offset per
  // axis, and a closing misses the cloth entirely with this probability.
  double grasp_offset_sd_m = 0.004;
  double grasp_miss_probability = 0.02;
  // The arm drives report the efforts that hold the cloth's pull on the grippers
  // (ClothWorld::gripper_force_n through robot::holding_efforts_nm), with Gaussian noise of this
  // standard deviation per joint and report (a drive's current sensing; the field's resolution is
  // 0.02 N·m).
  double effort_noise_sd_nm = 0.03;
  // Simulated time is paced to the wall clock, as real drives are; false runs as fast as it can
  // (tests).
  bool real_time = true;
  double duration_s = std::numeric_limits<double>::infinity();  // simulated, then run() returns
  int accept_timeout_ms = 30'000;  // how long run() waits for the daemon to connect the bus
};

class ServedWorld {
 public:
  // Builds and crumples the cloth (seeded) and starts listening on both sockets, so that a
  // client may connect as soon as this returns. `cameras` gives the intrinsics; the extrinsics of
  // every frame come from the emulated head joints (RobotModel::head_camera_pose), so the frames
  // look where the daemon pointed the head.
  static Result<std::unique_ptr<ServedWorld>> create(const WorldGarment& garment,
                                                     const robot::RobotModel& robot,
                                                     const vision::StereoRig& cameras,
                                                     std::uint64_t seed,
                                                     const ServeOptions& options);
  ~ServedWorld();
  ServedWorld(const ServedWorld&) = delete;
  ServedWorld& operator=(const ServedWorld&) = delete;

  // Waits for the bus client, then steps the world until keep_running() is false, the duration
  // has passed or the bus client goes away (ok), or the physics fails (its error).
  Status run(const std::function<bool()>& keep_running);

 private:
  struct State;
  // The ground truth now, to options.truth_path (nothing when it is empty).
  Status write_truth() const;
  explicit ServedWorld(std::unique_ptr<State> state);
  std::unique_ptr<State> state_;
};

}  // namespace unfurl::world
