#include "unfurl/robot/two_arm_motion.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "unfurl/core/strings.hpp"
#include "unfurl/robot/ik.hpp"

namespace unfurl::robot {

namespace {

double tool_distance_m(const RobotModel& robot, const ArmJoints& left, const ArmJoints& right) {
  return (robot.tool_pose(Side::left, left).translation() -
          robot.tool_pose(Side::right, right).translation())
      .norm();
}

Eigen::Isometry3d between(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double s) {
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.translation() = (1 - s) * a.translation() + s * b.translation();
  out.linear() =
      Eigen::Quaterniond(a.linear()).slerp(s, Eigen::Quaterniond(b.linear())).toRotationMatrix();
  return out;
}

// Between two waypoints 5 cm apart no joint turns far, and the tools keep their distance.
constexpr double kMaxWaypointJointStepRad = 0.5;
constexpr double kMaxWaypointPartingM = 0.003;

}  // namespace

double joint_path_separation_excess_m(const RobotModel& robot, const TwoArmJoints& from,
                                      const TwoArmJoints& to, int samples) {
  const double start_m = tool_distance_m(robot, from.left, from.right);
  const double end_m = tool_distance_m(robot, to.left, to.right);
  double excess_m = 0;
  for (int k = 1; k < samples; ++k) {
    const double s = double(k) / samples;
    const double along_m = tool_distance_m(robot, from.left + s * (to.left - from.left),
                                           from.right + s * (to.right - from.right));
    excess_m = std::max(excess_m, along_m - ((1 - s) * start_m + s * end_m));
  }
  return excess_m;
}

Result<std::vector<TwoArmJoints>> straight_two_arm_path(const RobotModel& robot,
                                                        const TwoArmJoints& from,
                                                        const TwoArmJoints& to, double step_m) {
  const Eigen::Isometry3d left_from = robot.tool_pose(Side::left, from.left);
  const Eigen::Isometry3d left_to = robot.tool_pose(Side::left, to.left);
  const Eigen::Isometry3d right_from = robot.tool_pose(Side::right, from.right);
  const Eigen::Isometry3d right_to = robot.tool_pose(Side::right, to.right);
  const double travel_m = std::max((left_to.translation() - left_from.translation()).norm(),
                                   (right_to.translation() - right_from.translation()).norm());
  const int steps = std::max(1, static_cast<int>(std::ceil(travel_m / step_m)));
  std::vector<TwoArmJoints> path;
  TwoArmJoints previous = from;
  for (int k = 1; k <= steps; ++k) {
    const double s = double(k) / steps;
    TwoArmJoints next = to;
    for (const Side side : {Side::left, Side::right}) {
      if (k == steps) break;
      const bool left = side == Side::left;
      const Eigen::Isometry3d target =
          left ? between(left_from, left_to, s) : between(right_from, right_to, s);
      // Seeded where the joint-space line would be, nearer than the previous waypoint to the
      // branch `to` is on.
      const ArmJoints& a = left ? from.left : from.right;
      const ArmJoints& b = left ? to.left : to.right;
      const ArmJoints seed = (left ? previous.left : previous.right) + (b - a) / steps;
      const IkAttempt attempt = solve_ik_from(robot, side, target, seed);
      if (!attempt.converged) {
        return Error{cat("the ", left ? "left" : "right", " tool's straight way, ", k, " of ",
                         steps, ": no IK within the limits (", attempt.position_error_m * 1000,
                         " mm off)")};
      }
      // A continuous joint (the wrist roll) may come back a whole turn away: the same pose.
      (left ? next.left : next.right) = robot.nearest_turn(side, attempt.q, seed);
    }
    // One descent can land on another branch (an elbow flipped), and the joint-space step to
    // it would swing the tools apart: such a way is refused, not taken.
    const double joint_step_rad = std::max((next.left - previous.left).cwiseAbs().maxCoeff(),
                                           (next.right - previous.right).cwiseAbs().maxCoeff());
    const double parting_m = joint_path_separation_excess_m(robot, previous, next, 8);
    if (joint_step_rad > kMaxWaypointJointStepRad || parting_m > kMaxWaypointPartingM) {
      return Error{cat("the straight way, ", k, " of ", steps, ": a joint turns ", joint_step_rad,
                       " rad and the tools part by ", parting_m * 1000,
                       " mm from the waypoint before (another IK branch)")};
    }
    path.push_back(next);
    previous = next;
  }
  return path;
}

}  // namespace unfurl::robot
