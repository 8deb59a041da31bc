#include "unfurl/world/served_world.hpp"

#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>
#include <random>
#include <thread>

#include "unfurl/core/atomic_file.hpp"
#include "unfurl/core/log.hpp"
#include "unfurl/core/strings.hpp"
#include "unfurl/hw/camera_stream.hpp"
#include "unfurl/hw/clock.hpp"
#include "unfurl/hw/drive_emulator.hpp"
#include "unfurl/hw/loopback_transport.hpp"
#include "unfurl/robot/tool_force.hpp"
#include "unfurl/world/camera_render.hpp"
#include "unfurl/world/cloth_world.hpp"
#include "unfurl/world/ground_truth.hpp"
#include "unfurl/world/motion.hpp"

namespace unfurl::world {
namespace {

// The physics advances in these slices; the drives, grippers and cameras are updated between.
constexpr double kSlice_s = 0.01;
constexpr double kTruthPeriod_s = 1.0;
// Reported jaw openings: open, closed on cloth, closed on nothing.
constexpr double kOpenOpening_m = 0.09;
constexpr double kHoldingOpening_m = 0.004;

hw::Side hw_side(int gripper) {
  return gripper == kLeftGripper ? hw::Side::left : hw::Side::right;
}
robot::Side robot_side(int gripper) {
  return gripper == kLeftGripper ? robot::Side::left : robot::Side::right;
}

hw::DriveEmulatorOptions emulator_options(const robot::RobotModel& robot) {
  hw::DriveEmulatorOptions options;
  options.gripper_initial_opening_m = kOpenOpening_m;
  for (int g : {kLeftGripper, kRightGripper}) {
    const auto& arm = robot.arm(robot_side(g));
    for (int j = 0; j < robot::kArmDof; ++j) {
      auto& limits = options.limits[hw::joint_slot(hw::arm_joint_node(hw_side(g), j))];
      const auto& joint = arm.joints[j];
      if (joint.limited()) {
        limits.lower_rad = joint.lower_rad;
        limits.upper_rad = joint.upper_rad;
      }
      limits.max_velocity_rad_s = std::min(limits.max_velocity_rad_s, joint.velocity_rad_s);
    }
  }
  for (const auto& [node, range] : {std::pair{hw::kBaseTravelNode, robot.base_travel_limits_m},
                                    std::pair{hw::kBaseLateralNode, robot.base_lateral_limits_m}}) {
    auto& base = options.limits[hw::joint_slot(node)];
    base.lower_rad = range[0];
    base.upper_rad = range[1];
    base.max_velocity_rad_s = robot.base_travel_speed_m_s;
  }
  return options;
}

hw::RawImage raw_image(const cv::Mat3b& image) {
  hw::RawImage raw{image.cols, image.rows, {}};
  raw.bgr.resize(static_cast<std::size_t>(image.cols) * image.rows * 3);
  for (int row = 0; row < image.rows; ++row) {
    std::memcpy(raw.bgr.data() + static_cast<std::size_t>(row) * image.cols * 3, image.ptr(row),
                static_cast<std::size_t>(image.cols) * 3);
  }
  return raw;
}

// Where the garment is laid out before crumpling: 0.25 m behind the table's front edge, where
// both arms reach it from above (pr2.yaml's table centre, x = 0.8, is beyond both arms).
Eigen::Vector2d layout_centre(const TableBox& table) {
  return {table.centre_m.x() - table.half_size_m.x() + 0.25, table.centre_m.y()};
}

// What each arm's drives feel holding the cloth's pull on its gripper.
void report_arm_efforts(const ClothWorld& cloth, hw::DriveEmulator& drives,
                        const robot::RobotModel& robot, double noise_sd_nm, std::mt19937_64& rng) {
  std::normal_distribution<double> noise(0.0, noise_sd_nm);
  for (int g : {kLeftGripper, kRightGripper}) {
    const auto q = drives.arm_positions(hw_side(g));
    const robot::ArmJoints efforts = robot::holding_efforts_nm(
        robot, robot_side(g), Eigen::Map<const robot::ArmJoints>(q.data()),
        cloth.gripper_force_n(g));
    for (int j = 0; j < robot::kArmDof; ++j) {
      drives.set_joint_effort(hw::arm_joint_node(hw_side(g), j),
                              efforts[j] + (noise_sd_nm > 0 ? noise(rng) : 0.0));
    }
  }
}

}  // namespace

struct ServedWorld::State {
  WorldGarment garment;
  robot::RobotModel robot;
  vision::StereoRig cameras;
  std::uint64_t seed = 0;
  ServeOptions options;
  std::unique_ptr<ClothWorld> cloth;
  std::optional<hw::LoopbackServer> bus_server;
  std::optional<hw::CameraStreamServer> camera_server;
  std::optional<hw::DriveEmulator> emulator;
  std::array<std::optional<hw::GripperCommand>, 2> applied;
  std::mt19937_64 grasp_rng;
  std::mt19937_64 effort_rng;
};

ServedWorld::ServedWorld(std::unique_ptr<State> state) : state_(std::move(state)) {}
ServedWorld::~ServedWorld() = default;

Result<std::unique_ptr<ServedWorld>> ServedWorld::create(const WorldGarment& garment,
                                                         const robot::RobotModel& robot,
                                                         const vision::StereoRig& cameras,
                                                         std::uint64_t seed,
                                                         const ServeOptions& options) {
  auto state = std::make_unique<State>();
  state->garment = garment;
  state->robot = robot;
  state->cameras = cameras;
  state->seed = seed;
  state->options = options;
  state->grasp_rng.seed(seed ^ 0x9e3779b97f4a7c15ULL);
  state->effort_rng.seed(seed ^ 0x6a09e667f3bcc909ULL);

  // The table the daemon plans against (pr2.yaml) is the table the cloth lies on.
  TableBox table;
  table.centre_m = robot.table.pose.translation();
  table.half_size_m = robot.table.half_extents_m;
  ClothParameters parameters;
  const double radius_m = parameters.sphere_radius_per_edge * mean_edge_length_m(garment.mesh.mesh);
  auto cloth = ClothWorld::create(
      garment.mesh.mesh,
      layout_flat(garment.mesh, table, radius_m, layout_centre(table), 1.6 + seed % 7), parameters,
      table);
  if (!cloth) return cloth.error();
  state->cloth = std::move(*cloth);
  for (int g : {kLeftGripper, kRightGripper}) state->cloth->set_gripper_pose(g, park_pose(g));
  // Dropped a little nearer than where it was laid out, within both arms' reach from above (the
  // table's centre is beyond them; a heap at x = 0.82 was).
  const Eigen::Vector2d heap_centre = layout_centre(table) - Eigen::Vector2d(0.03, 0);
  if (auto s = crumple(*state->cloth, seed, heap_centre); !s) return s.error();

  auto bus = hw::LoopbackServer::listen(options.bus_path);
  if (!bus) return bus.error();
  state->bus_server.emplace(std::move(*bus));
  auto camera = hw::CameraStreamServer::listen(options.camera_path);
  if (!camera) return camera.error();
  state->camera_server.emplace(std::move(*camera));
  state->emulator.emplace(emulator_options(robot));
  return std::unique_ptr<ServedWorld>(new ServedWorld(std::move(state)));
}

namespace {

// A gripper command the drive accepted becomes jaws closing on (or opening from) the cloth, and
// the drive then reports what the jaws hold.
// Returns whether the jaws hold cloth afterwards.
bool apply_gripper_command(ClothWorld& cloth, hw::DriveEmulator& drives, int g,
                           const hw::GripperCommand& command, const ServeOptions& options,
                           std::mt19937_64& rng) {
  if (command.action == hw::GripperAction::open) {
    cloth.open_gripper(g);
    drives.set_gripper_state(hw_side(g), kOpenOpening_m, 0.0, false);
    return false;
  }
  std::normal_distribution<double> offset(0.0, options.grasp_offset_sd_m);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const Eigen::Vector3d jaw_offset_m(offset(rng), offset(rng), offset(rng));
  const bool missed = unit(rng) < options.grasp_miss_probability;
  const bool holding =
      !missed && !cloth.close_gripper(g, JawGeometry{}, jaw_offset_m).vertices.empty();
  if (missed) cloth.open_gripper(g);
  const char* name = g == kLeftGripper ? "left" : "right";
  if (missed) {
    log::notice(
        cat("world: the ", name, " gripper's jaws missed the cloth (grasp_miss_probability)"));
  } else if (!holding) {
    // Where the cloth nearest the jaws was (jaws frame: x the closing direction, z the approach):
    // what a closing on nothing came short of.
    const Eigen::Isometry3d to_jaws =
        Eigen::Translation3d(-jaw_offset_m) * cloth.gripper_pose(g).inverse();
    const Eigen::Matrix3Xd x = cloth.positions_m();
    Eigen::Vector3d nearest = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
    for (Eigen::Index v = 0; v < x.cols(); ++v) {
      const Eigen::Vector3d local = to_jaws * Eigen::Vector3d(x.col(v));
      if (local.norm() < nearest.norm()) nearest = local;
    }
    const Eigen::Vector3d cm = (nearest * 1000).array().round() / 10;
    log::notice(cat("world: the ", name, " gripper's jaws closed on nothing; the nearest cloth ",
                    "vertex was at (", cm.x(), ", ", cm.y(), ", ", cm.z(),
                    ") cm in the jaws' frame (x closing, z approach)"));
  }
  drives.set_gripper_state(hw_side(g), holding ? kHoldingOpening_m : 0.0,
                           holding ? command.force_n : 0.0, holding);
  return holding;
}

// The head cameras as the emulated head joints point them: the calibration's intrinsics, the
// extrinsics from the head kinematics, so the daemon can look where it needs to.
Status send_frame(hw::CameraStreamSender& camera, const ClothWorld& cloth,
                  const vision::StereoRig& calibration, const robot::RobotModel& robot,
                  const std::array<double, hw::kHeadJointCount>& head_rad, std::uint64_t seed,
                  std::uint64_t sequence) {
  vision::StereoRig cameras = calibration;
  cameras.left.world_from_camera =
      robot.head_camera_pose(head_rad[0], head_rad[1], robot::StereoEye::left);
  cameras.right.world_from_camera =
      robot.head_camera_pose(head_rad[0], head_rad[1], robot::StereoEye::right);
  const Eigen::Matrix3Xd x = cloth.positions_m();
  const RenderScene scene = scene_of(cloth, x);
  hw::StereoFrame frame;
  frame.timestamp_ns = hw::steady_now_ns();
  frame.sequence = sequence;
  const std::uint64_t noise_seed = seed * 1'000'003 + sequence * 2;
  frame.left = raw_image(render_camera_frame(cameras.left, scene, {}, noise_seed));
  frame.right = raw_image(render_camera_frame(cameras.right, scene, {}, noise_seed + 1));
  return camera.send(frame);
}

}  // namespace

Status ServedWorld::write_truth() const {
  if (state_->options.truth_path.empty()) return {};
  return write_file_atomic(state_->options.truth_path,
                           to_json(ground_truth(*state_->cloth, state_->garment)) + "\n");
}

Status ServedWorld::run(const std::function<bool()>& keep_running) {
  State& s = *state_;
  auto accepted = s.bus_server->accept(s.options.accept_timeout_ms);
  if (!accepted) return Error{cat("world: no client on the bus: ", accepted.error().message)};
  std::unique_ptr<hw::CanTransport> bus = std::move(*accepted);
  if (auto f = bus->set_filters(hw::DriveEmulator::listen_filters()); !f) return f;
  std::optional<hw::CameraStreamSender> camera;

  ClothWorld& cloth = *s.cloth;
  hw::DriveEmulator& drives = *s.emulator;
  const double start_s = cloth.time_s();
  auto wall_start = std::chrono::steady_clock::now();
  double next_frame_s = 0, next_truth_s = 0;
  std::uint64_t frame_sequence = 0;
  std::array<std::vector<int>, 2> last_held;
  std::array<bool, 2> jaws_on_cloth{false, false};
  bool heartbeat_lost = false;
  double behind_s = 0, next_behind_notice_s = 1.0;

  while (keep_running()) {
    const double elapsed_s = cloth.time_s() - start_s;
    if (elapsed_s >= s.options.duration_s) break;
    const auto now_ns = static_cast<int64_t>(std::llround(elapsed_s * 1e9));

    if (auto pumped = hw::pump_drive_emulator(drives, *bus, now_ns); !pumped) {
      log::notice(cat("world: the bus client is gone (", pumped.error().message, "); stopping"));
      break;
    }
    // The arms and the head ride on the base; the table and the cloth stay where they are.
    s.robot.base_travel_m = drives.base_travel_m();
    s.robot.base_lateral_m = drives.base_lateral_m();
    for (int g : {kLeftGripper, kRightGripper}) {
      const auto q = drives.arm_positions(hw_side(g));
      cloth.set_gripper_pose(
          g, s.robot.tool_pose(robot_side(g), Eigen::Map<const robot::ArmJoints>(q.data())));
      const auto command = drives.gripper_command(hw_side(g));
      if (command && command != s.applied[g]) {
        s.applied[g] = command;
        jaws_on_cloth[size_t(g)] =
            apply_gripper_command(cloth, drives, g, *command, s.options, s.grasp_rng);
      }
    }
    if (auto advanced = cloth.advance(kSlice_s); !advanced) return advanced;
    // Cloth pulled out of closed jaws (the world's slip force): they close the rest of the way,
    // and the drive reports closed on nothing, as a real gripper's encoder would.
    for (int g : {kLeftGripper, kRightGripper}) {
      if (!jaws_on_cloth[size_t(g)] || !cloth.grasp(g).vertices.empty()) continue;
      jaws_on_cloth[size_t(g)] = false;
      drives.set_gripper_state(hw_side(g), 0.0, 0.0, false);
      const double apart_m = (cloth.gripper_pose(kLeftGripper).translation() -
                              cloth.gripper_pose(kRightGripper).translation())
                                 .norm();
      log::notice(cat("world: the cloth slipped out of the ", g == kLeftGripper ? "left" : "right",
                      " gripper's jaws (the last vertex pulled with ",
                      std::round(cloth.last_slip_force_n(g) * 10) / 10, " N; the grippers ",
                      std::round(apart_m * 1000) / 1000, " m apart)"));
    }
    report_arm_efforts(cloth, drives, s.robot, s.options.effort_noise_sd_nm, s.effort_rng);

    if (!camera) {
      if (auto client = s.camera_server->accept(0); client) camera.emplace(std::move(*client));
    }
    if (camera && elapsed_s >= next_frame_s) {
      next_frame_s += 1.0 / s.options.camera_rate_hz;
      if (auto sent = send_frame(*camera, cloth, s.cameras, s.robot, drives.head_positions(),
                                 s.seed, frame_sequence++);
          !sent) {
        log::notice(cat("world: camera client dropped: ", sent.error().message));
        camera.reset();
      }
    }
    const bool held_changed =
        last_held[0] != cloth.grasp(0).vertices || last_held[1] != cloth.grasp(1).vertices;
    if (held_changed || elapsed_s >= next_truth_s) {
      last_held = {cloth.grasp(0).vertices, cloth.grasp(1).vertices};
      next_truth_s = elapsed_s + kTruthPeriod_s;
      if (auto written = write_truth(); !written) return written;
    }
    if (drives.heartbeat_lost() != heartbeat_lost) {
      heartbeat_lost = drives.heartbeat_lost();
      log::notice(heartbeat_lost
                      ? "world: the drives lost the bus heartbeat: they hold where they are"
                      : "world: the heartbeat is back; the drives take targets again");
    }
    if (s.options.real_time) {
      // Never faster than real time. The drives' heartbeat watchdog runs on world time and the
      // daemon's heartbeats come every 10 ms of wall time, so a world that fell behind (the
      // cloth's contacts, a busy machine) and then caught up could see 100 ms of world time
      // between two of them and hold the drives: an arm would stop short of its target with
      // nothing said. (Three parks in two demos stopped so, one joint short; whether this was
      // why is not established: the world did not log a heartbeat loss then, and in the next
      // two demos, one with catching up, it neither lost one nor fell 1 s behind in all.)
      // Behind, the world carries on from now instead.
      const auto due = wall_start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                        std::chrono::duration<double>(cloth.time_s() - start_s));
      const auto now = std::chrono::steady_clock::now();
      if (due > now) {
        std::this_thread::sleep_until(due);
      } else {
        const auto behind = now - due;
        wall_start += behind;
        behind_s += std::chrono::duration<double>(behind).count();
        if (behind_s >= next_behind_notice_s) {
          log::notice(cat("world: ", std::round(behind_s * 10) / 10,
                          " s behind real time in all so far (",
                          std::round(cloth.time_s() - start_s),
                          " s of world time): it carries on from now each time, never faster"));
          next_behind_notice_s = behind_s + 10.0;
        }
      }
    }
  }
  return write_truth();
}

}  // namespace unfurl::world
