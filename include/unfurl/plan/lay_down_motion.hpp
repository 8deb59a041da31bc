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
//   carry    the grippers over `carry_point_m` (the hang's place, base frame), `carry_lift_m`
//            above the start's height (at the start's height where the arms cannot reach that);
//            the same joints hold the garment in front of the table before the base drives up
//            to it, so the garment crosses the table's edge clear of it;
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
// deep can be laid down so from pr2.yaml's robot at the table.
//
// A LaidDown of the side drag (lay_down.hpp) is laid by driving the base instead, with the arms'
// joints held while it drives (ARCHITECTURE.md, "The side drag"):
//   lower    the base backed off to hang_base_travel_m in front of the table, the grippers bring
//            the hang (their line along y, over carry_point_m) down to the drag height;
//   turn     the grippers' line turns by 90° about the vertical in turn_steps, to along x with the
//            left gripper nearer, to where the drag holds it (base frame);
//   beside   the base drives sideways until the grippers are side_gap_m beyond the table's left
//            edge: the hang is beside the table, below its top;
//   approach the base drives up to the table, the hang beside it;
//   drag     the base drives right until the grippers are over lay_down's gripper points: the
//            cloth comes up over the left edge and lies flat behind the grippers;
//   release  the grippers lower to release_height_m and open; retreat as above.
// The drag's joints hold the tool points drag_height_m over the table; turn's last, beside,
// approach and drag share them. Where in the base frame the drag holds the grippers
// (drag_lateral_m) and at which yaws and pitch (drag_yaws_rad, drag_pitches_rad) is the first
// combination whose whole motion the arms can make; the drag's joints are checked against the
// table at every drag_check_step_m of the base's way.
//
// Every waypoint carries the base position it is made at; a waypoint is executed by driving the
// base there (the arms holding their joints), then moving the arms to its joints.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <vector>

#include "unfurl/core/result.hpp"
#include "unfurl/plan/lay_down.hpp"
#include "unfurl/robot/reach.hpp"
#include "unfurl/robot/robot_model.hpp"

namespace unfurl::plan {

struct LayDownMotionOptions {
  Eigen::Vector3d carry_point_m{0.60, 0.0, 0.0};  // base frame; z unused (the start's height)
  double clearance_m = 0.03;
  // The world's cloth hangs longer than the model's (it stretches: the truth's largest stretch
  // was 1.06 in the infant pants' e2e seed 18 two-point hang, 1.19 at seed 17's end, where the
  // model's strain limit is 1.03), so a carry at the start's height could bring the hang's bottom
  // against the table's front as the base drives up. Added for seed 18's pants, found off the
  // table after their lay-down; that turned out to be the near-edge margin (planner.yaml), but
  // the runs with the 8 cm margin were made with this lift, so it stays until measured without.
  double carry_lift_m = 0.10;
  double release_height_m = 0.02;
  double retreat_height_m = 0.12;
  double step_m = 0.03;
  double max_joint_step_rad = 0.8;
  std::vector<double> pitches_rad = {0.0, 0.2, 0.4, 0.6, 0.8};
  // Where the base stands while the garment hangs in front of the table (the daemon's
  // hang.base_travel_m): the draw back's carry and the side drag's first waypoints are made there.
  double hang_base_travel_m = -0.5;
  // Side drag. The drag height is above the release height: the right arm's reach over the far
  // side of the table grows with it (at 2 cm a 0.44 m separation was out of reach).
  double side_gap_m = 0.06;
  double drag_height_m = 0.04;
  int turn_steps = 6;
  double drag_check_step_m = 0.1;
  std::vector<double> drag_lateral_m = {-0.15, -0.2, -0.1, -0.25};
  // {left, right} approach yaws: the near (left) gripper reaches at any; the far one only near
  // forward. Pitches in order of how often they reached in a one-off sweep of separations
  // 0.30–0.44 m and laterals −0.25..−0.10 m (not rerun by any test; SideDragMotion plans 0.44 m).
  std::vector<std::array<double, 2>> drag_yaws_rad = {
      {-0.35, 0.0}, {-0.35, 0.35}, {0.0, 0.0}, {-0.35, -0.35}, {-0.8, 0.0}};
  std::vector<double> drag_pitches_rad = {0.4, 0.6, 0.2, 0.8};
};

struct LayDownWaypoint {
  enum class Kind { carry, start, descent, lower, turn, beside, approach, drag, release, retreat };
  Kind kind = Kind::descent;
  double base_travel_m = 0, base_lateral_m = 0;  // robot::RobotModel::with_base_at
  double pitch_rad = 0;                          // of the tool poses' approach
  Eigen::Isometry3d left = Eigen::Isometry3d::Identity(), right = Eigen::Isometry3d::Identity();
  robot::ArmJoints left_q = robot::ArmJoints::Zero(), right_q = robot::ArmJoints::Zero();
};
const char* to_string(LayDownWaypoint::Kind kind);

struct LayDownMotion {
  LayDownWay way = LayDownWay::draw_back;
  double pitch_rad = 0;  // at the start (draw back), of the drag (side drag)
  // Draw back: carry, start, descent…, release, retreat.
  // Side drag: lower, turn…, beside, approach, drag, release, retreat.
  std::vector<LayDownWaypoint> waypoints;
};

// The motion of laid.way, planned with `robot` standing at the table (its base position is the
// approach's and the descent's or drag's travel).
// Errors: no start pitch (draw back) or drag pose (side drag) leads through every waypoint; the
// message names the depth, the separation, the waypoint and arm that failed in the attempt that
// got farthest, and the reach test's reason.
Result<LayDownMotion> plan_lay_down_motion(const robot::RobotModel& robot, const LaidDown& laid,
                                           const LayDownMotionOptions& options = {});
Result<LayDownMotion> plan_side_drag_motion(const robot::RobotModel& robot, const LaidDown& laid,
                                            const LayDownMotionOptions& options);

// The side drag of a hang (`hanging_m` held by `left_vertex`, `right_vertex`, as lay_down
// takes it): its layout with `placement` and the motion that lays it so, or — where the arms
// cannot make that motion — with the left gripper 5 cm nearer the near edge at a time, and last
// with near_edge_side_drag(placement) (only as far in as the model's cloth needs). No layout
// whose cloth lies nearer the near edge than placement.side_min_near_edge_clearance_m. An Error
// when no motion can be made (the reasons farthest in and nearest the edge).
struct SideDrag {
  LaidDown laid;
  LayDownMotion motion;
};
Result<SideDrag> plan_side_drag(const robot::RobotModel& robot, const Eigen::Matrix3Xd& hanging_m,
                                int left_vertex, int right_vertex,
                                const LayDownPlacement& placement,
                                const LayDownMotionOptions& options);

}  // namespace unfurl::plan
