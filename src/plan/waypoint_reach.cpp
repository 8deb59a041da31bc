#include "waypoint_reach.hpp"

#include <algorithm>

#include "unfurl/core/strings.hpp"
#include "unfurl/robot/reach.hpp"

namespace unfurl::plan::detail {

std::string xyz(const Eigen::Vector3d& p) {
  return cat("(", p.x(), ", ", p.y(), ", ", p.z(), ")");
}

std::string reach_pair(const robot::RobotModel& robot, const Eigen::Isometry3d& left,
                       const Eigen::Isometry3d& right, const LayDownWaypoint* from,
                       bool check_branch, double max_joint_step_rad, robot::ArmJoints& left_q,
                       robot::ArmJoints& right_q) {
  robot::ReachOptions options;
  if (from) options.first_seed = from->left_q;
  const robot::ReachAnswer l =
      robot::check_reach(robot, robot::Side::left, left, from ? &from->right_q : nullptr, options);
  if (!l.reachable)
    return cat("the left arm cannot reach ", xyz(left.translation()), ": ", l.reason);
  if (from) options.first_seed = from->right_q;
  const robot::ReachAnswer r = robot::check_reach(robot, robot::Side::right, right, &l.q, options);
  if (!r.reachable) {
    return cat("the right arm cannot reach ", xyz(right.translation()), ": ", r.reason);
  }
  left_q = from ? robot.nearest_turn(robot::Side::left, l.q, from->left_q) : l.q;
  right_q = from ? robot.nearest_turn(robot::Side::right, r.q, from->right_q) : r.q;
  if (from && check_branch) {
    const double left_step = (left_q - from->left_q).cwiseAbs().maxCoeff();
    const double right_step = (right_q - from->right_q).cwiseAbs().maxCoeff();
    if (std::max(left_step, right_step) > max_joint_step_rad) {
      return cat("a joint of the ", left_step >= right_step ? "left" : "right", " arm turns ",
                 std::max(left_step, right_step),
                 " rad from the neighbouring waypoint (another IK branch)");
    }
  }
  return {};
}

}  // namespace unfurl::plan::detail
