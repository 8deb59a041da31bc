// What the two lay-down motions (lay_down_motion.cpp: the draw back, side_drag_motion.cpp: the
// side drag) share: both arms to a waypoint's two tool poses on one IK branch.
#pragma once

#include <Eigen/Geometry>
#include <string>

#include "unfurl/plan/lay_down_motion.hpp"
#include "unfurl/robot/robot_model.hpp"

namespace unfurl::plan::detail {

std::string xyz(const Eigen::Vector3d& p);

// Both arms to `left`, `right` on `robot`: the left against the right where `from` holds it (not
// checked without `from`), then the right against the left's solution, each seeded by `from`'s
// joints (robot::ReachOptions::first_seed) and turned to the nearest equivalent of them. With
// `check_branch`, a joint turning more than `max_joint_step_rad` from `from` is refused: another
// IK branch would swing the arm through the cloth between two close poses. Returns why not;
// empty when `left_q`, `right_q` are set.
std::string reach_pair(const robot::RobotModel& robot, const Eigen::Isometry3d& left,
                       const Eigen::Isometry3d& right, const LayDownWaypoint* from,
                       bool check_branch, double max_joint_step_rad, robot::ArmJoints& left_q,
                       robot::ArmJoints& right_q);

}  // namespace unfurl::plan::detail
