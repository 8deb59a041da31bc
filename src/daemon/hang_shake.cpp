// GarmentRunSteps::shake_hang, beyond the paper: the holder shakes a one-gripper hang up and down
// before the head looks at it. In the world a crumpled garment held by one point often stays
// bunched where the simulation hangs it straight (README "The folded hang"), and the lowest-point
// transition then loses the truth at the next grasp; a few cycles of a shake faster than gravity
// (peak acceleration (2πf)²·A > g) let the cloth fall open. The tool follows
// z(t) = z₀ + A·sin(2πft), sampled every kSample_s, each sample's joints from IK on the last
// one's branch and streamed to the drives with the velocity that reaches it in one sample.
#include <chrono>
#include <cmath>
#include <numbers>
#include <thread>

#include "garment_run_support.hpp"
#include "unfurl/core/strings.hpp"
#include "unfurl/daemon/garment_run_steps.hpp"
#include "unfurl/robot/reach.hpp"

namespace unfurl::daemon {

using namespace run_support;

namespace {
constexpr double kSample_s = 0.02;
}  // namespace

Status GarmentRunSteps::shake_hang(hw::Side side, StepContext& ctx) {
  const HangConfig& hang = config_.hang;
  if (hang.shake_cycles <= 0) return {};
  auto start_q = measured_joints(side);
  if (!start_q) return start_q.error();
  auto other_q = measured_joints(other(side));
  if (!other_q) return other_q.error();
  const Eigen::Isometry3d start = robot_.tool_pose(robot_side(side), *start_q);
  const int samples = int(std::lround(hang.shake_cycles / hang.shake_frequency_hz / kSample_s));
  std::vector<robot::ArmJoints> path;
  path.reserve(size_t(samples));
  robot::ReachOptions options;
  options.first_seed = *start_q;
  const robot::ArmModel& arm = robot_.arm(robot_side(side));
  for (int k = 1; k <= samples; ++k) {
    Eigen::Isometry3d pose = start;
    pose.translation().z() +=
        hang.shake_amplitude_m *
        std::sin(2 * std::numbers::pi * hang.shake_frequency_hz * k * kSample_s);
    const robot::ReachAnswer answer =
        robot::check_reach(robot_, robot_side(side), pose, &*other_q, options);
    if (!answer.reachable) {
      ctx.progress(cat("no shake: the ", name_of(side), " arm cannot reach ",
                       std::round(pose.translation().z() * 100) / 100, " m high (", answer.reason,
                       ")"));
      return {};
    }
    const robot::ArmJoints& previous = path.empty() ? *start_q : path.back();
    // IK may give a continuous joint (the rolls) a whole turn away: the same pose.
    const robot::ArmJoints q = robot_.nearest_turn(robot_side(side), answer.q, previous);
    for (int j = 0; j < robot::kArmDof; ++j) {
      const double needed_rad_s = std::abs(q[j] - previous[j]) / kSample_s;
      if (needed_rad_s > arm.joints[j].velocity_rad_s) {
        ctx.progress(cat("no shake: ", arm.joints[j].name, " would need ",
                         std::round(needed_rad_s * 100) / 100, " rad/s, beyond its ",
                         arm.joints[j].velocity_rad_s, " rad/s"));
        return {};
      }
    }
    options.first_seed = q;
    path.push_back(q);
  }
  ctx.progress(cat("shaking the hang: ", hang.shake_cycles, " cycles of ±",
                   std::round(hang.shake_amplitude_m * 100), " cm at ", hang.shake_frequency_hz,
                   " Hz"));
  const auto started = std::chrono::steady_clock::now();
  std::vector<double> position(robot::kArmDof), velocity(robot::kArmDof);
  for (size_t k = 0; k < path.size(); ++k) {
    if (ctx.estopped()) return Error{"e-stop during the shake"};
    const robot::ArmJoints& previous = k == 0 ? *start_q : path[k - 1];
    for (int j = 0; j < robot::kArmDof; ++j) {
      position[j] = path[k][j];
      velocity[j] = std::max(0.05, std::abs(path[k][j] - previous[j]) / kSample_s);
    }
    if (auto s = rig_.arm(side).set_joint_targets(position, velocity); !s) return s;
    ctx.check_in();
    std::this_thread::sleep_until(started + std::chrono::duration<double>(kSample_s * (k + 1)));
  }
  // The last sample is within a sample's motion of the start; end exactly there.
  return move_arm(side, *start_q, kCarrySpeed_rad_s, ctx);
}

}  // namespace unfurl::daemon
