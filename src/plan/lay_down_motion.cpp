#include "unfurl/plan/lay_down_motion.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>

#include "unfurl/core/strings.hpp"
#include "waypoint_reach.hpp"

namespace unfurl::plan {

const char* to_string(LayDownWaypoint::Kind kind) {
  switch (kind) {
    case LayDownWaypoint::Kind::carry:
      return "carry";
    case LayDownWaypoint::Kind::start:
      return "start";
    case LayDownWaypoint::Kind::descent:
      return "descent";
    case LayDownWaypoint::Kind::lower:
      return "lower";
    case LayDownWaypoint::Kind::turn:
      return "turn";
    case LayDownWaypoint::Kind::beside:
      return "beside";
    case LayDownWaypoint::Kind::approach:
      return "approach";
    case LayDownWaypoint::Kind::drag:
      return "drag";
    case LayDownWaypoint::Kind::release:
      return "release";
    case LayDownWaypoint::Kind::retreat:
      return "retreat";
  }
  return "?";
}

namespace {

// The side drag's left gripper moves towards the near edge this much at a time where the arms
// cannot lay the garment farther in (plan_side_drag).
constexpr double kSideDragInsetStep_m = 0.05;

struct Point {
  LayDownWaypoint::Kind kind;
  Eigen::Vector3d left, right;
};

using detail::xyz;

// The waypoints' tool points; the descent parameter s is the distance beyond the release.
std::vector<Point> tool_points(const robot::RobotModel& robot, const LaidDown& laid,
                               const LayDownMotionOptions& options, double carry_lift_m) {
  const double top = robot.table_top_z_m();
  const Eigen::Vector3d far = robot.table.pose.linear().col(0);
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d left_release(laid.left_gripper_m.x(), laid.left_gripper_m.y(), top);
  const Eigen::Vector3d right_release(laid.right_gripper_m.x(), laid.right_gripper_m.y(), top);
  const auto at = [&](double s, LayDownWaypoint::Kind kind) {
    const Eigen::Vector3d offset = s * far + (s + options.release_height_m) * up;
    return Point{kind, left_release + offset, right_release + offset};
  };
  const double s_start = laid.depth_m + options.clearance_m;
  std::vector<Point> points;
  Point start = at(s_start, LayDownWaypoint::Kind::start);
  // Carry: over the hang's place (base frame = world at the planner's travel), the grippers as
  // far apart as at the start and carry_lift_m higher.
  const Eigen::Vector3d carry_mid =
      robot.base_footprint_in_world() *
      Eigen::Vector3d(options.carry_point_m.x(), options.carry_point_m.y(), 0.0);
  const Eigen::Vector3d half = (start.left - start.right) / 2;
  const Eigen::Vector3d carry_centre(carry_mid.x(), carry_mid.y(), start.left.z() + carry_lift_m);
  points.push_back({LayDownWaypoint::Kind::carry, carry_centre + half, carry_centre - half});
  points.push_back(start);
  const int steps = std::max(1, static_cast<int>(std::ceil(s_start / options.step_m)));
  for (int k = 1; k < steps; ++k) {
    points.push_back(at(s_start * (1.0 - double(k) / steps), LayDownWaypoint::Kind::descent));
  }
  points.push_back(at(0.0, LayDownWaypoint::Kind::release));
  Point retreat = points.back();
  retreat.kind = LayDownWaypoint::Kind::retreat;
  retreat.left.z() += options.retreat_height_m;
  retreat.right.z() += options.retreat_height_m;
  points.push_back(retreat);
  return points;
}

struct Attempt {
  LayDownMotion motion;
  size_t failed_at = 0;  // waypoints solved before the failure; all of them on success
  std::string failure;
};

// Waypoints from the start (at `start_pitch`) on, each seeded by its predecessor so that the
// descent stays on one IK branch, at the pitch nearest the predecessor's that keeps every joint
// within max_joint_step_rad of it (the wrist tilts on the way down as the arm's joints near their
// limits); then the carry, seeded by the start (a joint-space move leads from it to the start).
Attempt try_start_pitch(const robot::RobotModel& robot, const std::vector<Point>& points,
                        double start_pitch, const LayDownMotionOptions& options) {
  Attempt attempt;
  attempt.motion.pitch_rad = start_pitch;
  std::vector<size_t> order;
  for (size_t i = 1; i < points.size(); ++i) order.push_back(i);
  order.push_back(0);
  std::vector<LayDownWaypoint> solved(points.size());
  const LayDownWaypoint* prev = nullptr;
  for (size_t n = 0; n < order.size(); ++n) {
    const size_t i = order[n];
    const Point& p = points[i];
    if (i == 0) prev = &solved[1];
    std::vector<double> pitches = {start_pitch};
    if (prev) {
      pitches = options.pitches_rad;
      std::stable_sort(pitches.begin(), pitches.end(), [&](double a, double b) {
        return std::abs(a - prev->pitch_rad) < std::abs(b - prev->pitch_rad);
      });
    }
    std::string failure;
    bool found = false;
    for (double pitch : pitches) {
      LayDownWaypoint w;
      w.kind = p.kind;
      w.pitch_rad = pitch;
      w.left = robot::grasp_pose_sideways(p.left, robot::Side::left, pitch);
      w.right = robot::grasp_pose_sideways(p.right, robot::Side::right, pitch);
      // The carry is reached from the start by a joint-space move: no branch to keep.
      const std::string why = detail::reach_pair(robot, w.left, w.right, prev, i != 0,
                                                 options.max_joint_step_rad, w.left_q, w.right_q);
      if (!why.empty()) {
        if (failure.empty()) failure = why;
        continue;
      }
      solved[i] = w;
      found = true;
      break;
    }
    if (!found) {
      attempt.failed_at = n;
      attempt.failure = cat("at the ", to_string(p.kind), " waypoint ", xyz((p.left + p.right) / 2),
                            " ", failure);
      return attempt;
    }
    prev = &solved[i];
  }
  attempt.motion.waypoints = std::move(solved);
  attempt.failed_at = order.size();
  return attempt;
}

}  // namespace

Result<LayDownMotion> plan_lay_down_motion(const robot::RobotModel& robot, const LaidDown& laid,
                                           const LayDownMotionOptions& options) {
  if (laid.way == LayDownWay::side_drag) return plan_side_drag_motion(robot, laid, options);
  if (options.pitches_rad.empty() || !(options.step_m > 0)) {
    return Error{"lay-down motion: no pitch to try or a non-positive step"};
  }
  std::optional<Attempt> farthest;
  // The carry lifted if the arms reach it so, else at the start's height.
  for (const double carry_lift_m : {options.carry_lift_m, 0.0}) {
    const std::vector<Point> points = tool_points(robot, laid, options, carry_lift_m);
    for (double pitch : options.pitches_rad) {
      Attempt attempt = try_start_pitch(robot, points, pitch, options);
      if (attempt.failed_at == points.size()) {
        // Every waypoint at the table, but the carry: its joints hold the garment in front of the
        // table while the base stands back.
        const Eigen::Vector3d back =
            robot.base_in_world.linear() *
            Eigen::Vector3d(options.hang_base_travel_m - robot.base_travel_m, 0, 0);
        for (LayDownWaypoint& w : attempt.motion.waypoints) {
          w.base_travel_m = robot.base_travel_m;
          w.base_lateral_m = robot.base_lateral_m;
          if (w.kind != LayDownWaypoint::Kind::carry) continue;
          w.base_travel_m = options.hang_base_travel_m;
          w.left.translation() += back;
          w.right.translation() += back;
        }
        return std::move(attempt.motion);
      }
      if (!farthest || attempt.failed_at > farthest->failed_at) farthest = std::move(attempt);
    }
    if (!(options.carry_lift_m > 0)) break;
  }
  return Error{cat("laying down a hang ", laid.depth_m, " m deep held ", laid.separation_m,
                   " m apart: no approach reaches every waypoint; starting at pitch ",
                   farthest->motion.pitch_rad, " rad, ", farthest->failure)};
}

Result<SideDrag> plan_side_drag(const robot::RobotModel& robot, const Eigen::Matrix3Xd& hanging_m,
                                int left_vertex, int right_vertex,
                                const LayDownPlacement& placement,
                                const LayDownMotionOptions& options) {
  std::optional<Error> too_near;  // the first layout refused for its cloth near the edge
  const auto with = [&](const LayDownPlacement& p) -> Result<SideDrag> {
    auto laid =
        lay_down(hanging_m, left_vertex, right_vertex, robot.table, p, LayDownWay::side_drag);
    if (!laid) return laid.error();
    const double left_in_m = in_from_near_edge_m(robot.table, laid->left_gripper_m);
    if (left_in_m - laid->near_overhang_m < placement.side_min_near_edge_clearance_m) {
      too_near = Error{cat("the side drag would lay cloth ", left_in_m - laid->near_overhang_m,
                           " m in from the near edge (the left gripper ", left_in_m,
                           " m in, the model's cloth ", laid->near_overhang_m,
                           " m beyond it; side_min_near_edge_clearance_m ",
                           placement.side_min_near_edge_clearance_m, ")")};
      return *too_near;
    }
    auto motion = plan_side_drag_motion(robot, *laid, options);
    if (!motion) return motion.error();
    return SideDrag{std::move(*laid), std::move(*motion)};
  };
  // Where the arms cannot make the motion so far in, as far in as they can: the layout nearest
  // the edge (the model's own overhang margin only) let a t-shirt held by its shoulders 0.20 m
  // apart slide off the table whole (side_drag_world_test), 0.05 m farther in than that kept it.
  // The layouts are tried farthest in first: one refused for its cloth near the edge, every
  // later one would be too.
  auto clear = with(placement);
  if (clear || too_near || !(placement.side_near_gripper_min_m > 0)) return clear;
  const std::string refusal = clear.error().message;
  for (double inset_m = placement.side_near_gripper_min_m - kSideDragInsetStep_m;
       inset_m > 1e-9 && !too_near; inset_m -= kSideDragInsetStep_m) {
    LayDownPlacement nearer = placement;
    nearer.side_near_gripper_min_m = inset_m;
    if (auto drag = with(nearer)) return drag;
  }
  auto near = too_near ? Result<SideDrag>(*too_near) : with(near_edge_side_drag(placement));
  if (near) return near;
  return Error{cat(refusal, "; nearer the edge: ", near.error().message)};
}

}  // namespace unfurl::plan
