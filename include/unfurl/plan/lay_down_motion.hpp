// The arm motion that lays a two-point hang down as lay_down.hpp predicts it: what hung lowest
// farthest from the robot, the grippers' line near_edge_margin_m in from the near edge.
//
// The grippers hold the hang at its pair-table separation and draw it back and down at 45° along
// the table's x axis: with the tool point at height h = s + release_height over the table and s
// in front of (farther than) where it lets go, the hang touches down at s = depth − release_height
// and every further step lays as much cloth flat as it lowers, so a point that hung δ deep lands δ
// (less the release height) beyond the grippers' line — the paper's drag (§VI: "the friction
// force of the table on the cloth acts similarly to gravity"). Waypoints, in the world frame of
// the robot model given (the planner's, at the table):
//   carry    the grippers over `carry_point_m` (the hang's place, base frame) at the start's
//            height; the same joints hold the garment in front of the table before the base
//            drives up to it, so the garment crosses the table's edge clear of it;
//   start    the lowest point `clearance_m` above the table at the far end of the descent;
//   descent  every `step_m` along the 45° line;
//   release  the tool points release_height_m over the table at lay_down's gripper points;
//   retreat  retreat_height_m straight up, after the grippers open.
// The tool is sideways (robot::grasp_pose_sideways), pitched down by one of `pitches_rad` at each
// waypoint: both arms reach it without colliding with the table or each other and without an IK
// branch jump from the previous waypoint (a joint turning more than max_joint_step_rad); the
// pitch nearest the previous waypoint's is taken, the start's in the order of `pitches_rad`.
//
// The reach is the hard part (docs/ARCHITECTURE.md, "The hang geometry"): the start lies depth +
// near_edge_margin beyond the near edge and depth above the table, so only hangs up to ~0.4 m
// deep can be laid down from pr2.yaml's robot at the table.
#pragma once

#include <Eigen/Geometry>
#include <vector>

#include "unfurl/core/result.hpp"
#include "unfurl/plan/lay_down.hpp"
#include "unfurl/robot/reach.hpp"
#include "unfurl/robot/robot_model.hpp"

namespace unfurl::plan {

struct LayDownMotionOptions {
  Eigen::Vector3d carry_point_m{0.60, 0.0, 0.0};  // base frame; z unused (the start's height)
  double clearance_m = 0.03;
  double release_height_m = 0.02;
  double retreat_height_m = 0.12;
  double step_m = 0.03;
  double max_joint_step_rad = 0.8;
  std::vector<double> pitches_rad = {0.0, 0.2, 0.4, 0.6, 0.8};
};

struct LayDownWaypoint {
  enum class Kind { carry, start, descent, release, retreat };
  Kind kind = Kind::descent;
  double pitch_rad = 0;  // of robot::grasp_pose_sideways
  Eigen::Isometry3d left = Eigen::Isometry3d::Identity(), right = Eigen::Isometry3d::Identity();
  robot::ArmJoints left_q = robot::ArmJoints::Zero(), right_q = robot::ArmJoints::Zero();
};
const char* to_string(LayDownWaypoint::Kind kind);

struct LayDownMotion {
  double pitch_rad = 0;                    // at the start
  std::vector<LayDownWaypoint> waypoints;  // carry, start, descent…, release, retreat
};

// Errors: no start pitch leads through every waypoint; the message names the depth, the separation,
// the waypoint and arm that failed at the pitch that got farthest, and the reach test's reason.
Result<LayDownMotion> plan_lay_down_motion(const robot::RobotModel& robot, const LaidDown& laid,
                                           const LayDownMotionOptions& options = {});

}  // namespace unfurl::plan
