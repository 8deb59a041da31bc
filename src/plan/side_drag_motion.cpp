// The side drag's arm and base motion (lay_down_motion.hpp; docs/ARCHITECTURE.md, "The side
// drag").
#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "unfurl/core/strings.hpp"
#include "unfurl/plan/lay_down_motion.hpp"
#include "waypoint_reach.hpp"

namespace unfurl::plan {

namespace {

using Kind = LayDownWaypoint::Kind;

using detail::xyz;

struct Attempt {
  std::vector<LayDownWaypoint> waypoints;
  std::string failure;  // empty on success
};

LayDownWaypoint at_base(const robot::RobotModel& robot, Kind kind, double travel_m,
                        double lateral_m, double pitch_rad, const robot::ArmJoints& left_q,
                        const robot::ArmJoints& right_q) {
  const robot::RobotModel moved = robot.with_base_at(travel_m, lateral_m);
  LayDownWaypoint w;
  w.kind = kind;
  w.base_travel_m = travel_m;
  w.base_lateral_m = lateral_m;
  w.pitch_rad = pitch_rad;
  w.left_q = left_q;
  w.right_q = right_q;
  w.left = moved.tool_pose(robot::Side::left, left_q);
  w.right = moved.tool_pose(robot::Side::right, right_q);
  return w;
}

// Every side-drag waypoint keeps to its neighbour's IK branch.
std::string reach_both(const robot::RobotModel& robot, const Eigen::Isometry3d& left,
                       const Eigen::Isometry3d& right, const LayDownWaypoint* seed,
                       double max_joint_step_rad, robot::ArmJoints& left_q,
                       robot::ArmJoints& right_q) {
  return detail::reach_pair(robot, left, right, seed, true, max_joint_step_rad, left_q, right_q);
}

}  // namespace

Result<LayDownMotion> plan_side_drag_motion(const robot::RobotModel& robot, const LaidDown& laid,
                                            const LayDownMotionOptions& options) {
  if (laid.way != LayDownWay::side_drag) {
    return Error{"side-drag motion: the garment was laid down for the draw back"};
  }
  if (options.turn_steps < 1 || !(options.drag_check_step_m > 0) ||
      options.drag_pitches_rad.empty() || options.drag_lateral_m.empty() ||
      options.drag_yaws_rad.empty()) {
    return Error{"side-drag motion: no turn step, drag check step, pitch, lateral or yaw to try"};
  }
  // The base drives along its own axes; the drag needs them along the table's.
  const Eigen::Matrix3d base_axes = robot.base_in_world.linear();
  const Eigen::Matrix3d table_axes = robot.table.pose.linear();
  if (!base_axes.isApprox(Eigen::Matrix3d::Identity(), 1e-9) ||
      !table_axes.isApprox(Eigen::Matrix3d::Identity(), 1e-9)) {
    return Error{cat("side-drag motion: ", robot.source,
                     ": the base and the table must stand square to the world (no rotation)")};
  }
  const Eigen::Vector3d base0 = robot.base_in_world.translation();
  const double table_travel = robot.base_travel_m;
  const double hang_travel = options.hang_base_travel_m;
  const double top = robot.table_top_z_m();
  const double left_edge_y = robot.table.pose.translation().y() + robot.table.half_extents_m.y();
  const Eigen::Vector3d lift(0, 0, top + options.drag_height_m);
  const Eigen::Vector3d left_release =
      Eigen::Vector3d(laid.left_gripper_m.x(), laid.left_gripper_m.y(), 0) + lift;
  const Eigen::Vector3d right_release =
      Eigen::Vector3d(laid.right_gripper_m.x(), laid.right_gripper_m.y(), 0) + lift;
  const Eigen::Vector3d mid_release = (left_release + right_release) / 2;
  const double half_separation = laid.separation_m / 2;
  const auto within = [](double v, const std::array<double, 2>& limits) {
    return v >= limits[0] - 1e-9 && v <= limits[1] + 1e-9;
  };
  if (!within(hang_travel, robot.base_travel_limits_m)) {
    return Error{cat("side-drag motion: the hang's base travel ", hang_travel, " m is outside ",
                     robot.source, "'s base.travel_limits_m")};
  }

  Attempt best;
  size_t best_count = 0;
  std::string limits_failure;
  for (double drag_lateral : options.drag_lateral_m) {
    // The base's sideways position at the drag's end (the grippers over their release points)
    // and its start (the grippers side_gap_m beyond the left edge).
    const double end_lateral = mid_release.y() - base0.y() - drag_lateral;
    const double start_lateral = left_edge_y + options.side_gap_m - base0.y() - drag_lateral;
    if (!within(end_lateral, robot.base_lateral_limits_m) ||
        !within(start_lateral, robot.base_lateral_limits_m)) {
      if (limits_failure.empty()) {
        limits_failure =
            cat("the drag from ", start_lateral, " to ", end_lateral, " m sideways leaves ",
                robot.source, "'s base.lateral_limits_m [", robot.base_lateral_limits_m[0], ", ",
                robot.base_lateral_limits_m[1], "]");
      }
      continue;
    }
    const robot::RobotModel at_drag = robot.with_base_at(table_travel, end_lateral);
    // Hopeless before any IK: a gripper farther from its shoulder than the arm reaches.
    const double far_m =
        std::max((left_release - at_drag.shoulder_position(robot::Side::left)).norm() -
                     at_drag.reach_bound_m(robot::Side::left),
                 (right_release - at_drag.shoulder_position(robot::Side::right)).norm() -
                     at_drag.reach_bound_m(robot::Side::right));
    if (far_m > 0) {
      if (best.failure.empty()) {
        best.failure = cat("at the drag's end ", xyz(mid_release), " a gripper is ", far_m,
                           " m beyond its arm's reach");
      }
      continue;
    }
    for (const auto& yaws : options.drag_yaws_rad) {
      for (double pitch : options.drag_pitches_rad) {
        Attempt attempt;
        robot::ArmJoints left_q, right_q;
        attempt.failure =
            reach_both(at_drag, robot::grasp_pose_horizontal(left_release, yaws[0], pitch),
                       robot::grasp_pose_horizontal(right_release, yaws[1], pitch), nullptr,
                       options.max_joint_step_rad, left_q, right_q);
        if (!attempt.failure.empty()) {
          attempt.failure = cat("at the drag's end ", xyz(mid_release), " ", attempt.failure);
        }
        // The drag's joints over the whole way, beside the table to the release.
        for (double step = end_lateral; attempt.failure.empty();
             step += options.drag_check_step_m) {
          const double lateral = std::min(step, start_lateral);
          for (double travel : {table_travel, hang_travel}) {
            const robot::RobotModel moved = robot.with_base_at(travel, lateral);
            const auto clearance = robot::arm_clearance(moved, robot::Side::left, left_q, &right_q);
            const auto right = robot::arm_clearance(moved, robot::Side::right, right_q, nullptr);
            if (clearance.table_m < 0 || right.table_m < 0 || clearance.other_arm_m < 0) {
              attempt.failure = cat("with the base ", lateral, " m sideways the arms holding the ",
                                    "drag touch the table or each other");
              break;
            }
          }
          if (lateral >= start_lateral) break;
        }
        std::vector<LayDownWaypoint> turn;  // from the turn's end back to the lower
        if (attempt.failure.empty()) {
          turn.push_back(at_base(robot, Kind::turn, hang_travel, 0.0, pitch, left_q, right_q));
          const robot::RobotModel at_hang = robot.with_base_at(hang_travel, 0.0);
          const Eigen::Vector3d hang_base = base0 + Eigen::Vector3d(hang_travel, 0, 0);
          const Eigen::Vector2d end_mid(mid_release.x() - base0.x() - table_travel, drag_lateral);
          const Eigen::Vector2d start_mid(options.carry_point_m.x(), options.carry_point_m.y());
          for (int k = options.turn_steps - 1; k >= 0 && attempt.failure.empty(); --k) {
            const double f = double(k) / options.turn_steps;
            const double angle = f * std::numbers::pi / 2;
            const Eigen::Vector2d mid = start_mid + f * (end_mid - start_mid);
            const Eigen::Vector3d centre = hang_base + Eigen::Vector3d(mid.x(), mid.y(), 0) + lift;
            const Eigen::Vector3d half(-half_separation * std::sin(angle),
                                       half_separation * std::cos(angle), 0);
            const double left_yaw = robot::sideways_yaw_rad(robot::Side::left) +
                                    f * (yaws[0] - robot::sideways_yaw_rad(robot::Side::left));
            const double right_yaw = robot::sideways_yaw_rad(robot::Side::right) +
                                     f * (yaws[1] - robot::sideways_yaw_rad(robot::Side::right));
            robot::ArmJoints lq, rq;
            const std::string failure =
                reach_both(at_hang, robot::grasp_pose_horizontal(centre + half, left_yaw, pitch),
                           robot::grasp_pose_horizontal(centre - half, right_yaw, pitch),
                           &turn.back(), options.max_joint_step_rad, lq, rq);
            if (!failure.empty()) {
              attempt.failure =
                  cat("turning the grippers' line, ", std::round(angle * 180 / std::numbers::pi),
                      "° from along y, at ", xyz(centre), " ", failure);
              break;
            }
            turn.push_back(
                at_base(robot, k == 0 ? Kind::lower : Kind::turn, hang_travel, 0.0, pitch, lq, rq));
          }
        }
        if (attempt.failure.empty()) {
          attempt.waypoints.assign(turn.rbegin(), turn.rend());
          attempt.waypoints.push_back(
              at_base(robot, Kind::beside, hang_travel, start_lateral, pitch, left_q, right_q));
          attempt.waypoints.push_back(
              at_base(robot, Kind::approach, table_travel, start_lateral, pitch, left_q, right_q));
          const LayDownWaypoint drag =
              at_base(robot, Kind::drag, table_travel, end_lateral, pitch, left_q, right_q);
          attempt.waypoints.push_back(drag);
          // Down to the release height, then up to the retreat's.
          const auto raised = [](const Eigen::Isometry3d& pose, double by_m) {
            Eigen::Isometry3d p = pose;
            p.translation().z() += by_m;
            return p;
          };
          const double down = options.release_height_m - options.drag_height_m;
          robot::ArmJoints lq, rq;
          attempt.failure = reach_both(at_drag, raised(drag.left, down), raised(drag.right, down),
                                       &drag, options.max_joint_step_rad, lq, rq);
          if (attempt.failure.empty()) {
            attempt.waypoints.push_back(
                at_base(robot, Kind::release, table_travel, end_lateral, pitch, lq, rq));
            const LayDownWaypoint& release = attempt.waypoints.back();
            attempt.failure = reach_both(at_drag, raised(release.left, options.retreat_height_m),
                                         raised(release.right, options.retreat_height_m), &release,
                                         options.max_joint_step_rad, lq, rq);
          }
          if (attempt.failure.empty()) {
            attempt.waypoints.push_back(
                at_base(robot, Kind::retreat, table_travel, end_lateral, pitch, lq, rq));
            LayDownMotion motion;
            motion.way = LayDownWay::side_drag;
            motion.pitch_rad = pitch;
            motion.waypoints = std::move(attempt.waypoints);
            return motion;
          }
          attempt.failure = cat("retreating from the release ", attempt.failure);
        }
        const size_t count = turn.size() + attempt.waypoints.size();
        if (best.failure.empty() || count > best_count) {
          best = std::move(attempt);
          best_count = count;
        }
      }
    }
  }
  return Error{
      cat("laying down a hang ", laid.depth_m, " m deep held ", laid.separation_m,
          " m apart by the side drag: ", best.failure.empty() ? limits_failure : best.failure)};
}

}  // namespace unfurl::plan
