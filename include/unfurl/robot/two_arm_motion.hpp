// Two arms carrying one garment between them. A straight line in joint space from one pose pair
// to another moves each tool along a curve, and the two curves need not keep the tools' distance:
// between a hang held 0.27 m apart and the side drag's start 0.27 m apart the grippers can part
// by more than the cloth between them, and cloth pulled out of a gripper is a lost garment. These
// say by how much a joint-space move parts the tools, and give the move as a chain of joint
// waypoints whose tools follow straight lines instead.
#pragma once

#include <utility>
#include <vector>

#include "unfurl/core/result.hpp"
#include "unfurl/robot/robot_model.hpp"

namespace unfurl::robot {

struct TwoArmJoints {
  ArmJoints left = ArmJoints::Zero();
  ArmJoints right = ArmJoints::Zero();
};

// Both arms move along straight joint-space lines from `from` to `to`, arriving together. The
// largest amount, over `samples` points of the way, by which the tools' distance exceeds the
// straight interpolation of its values at the two ends (metres; 0 when it never does).
double joint_path_separation_excess_m(const RobotModel& robot, const TwoArmJoints& from,
                                      const TwoArmJoints& to, int samples = 24);

// Waypoints (ending at `to`, `from` not included) whose tool poses lie on the straight lines
// (positions; orientations slerped) between the two ends' tool poses, at most `step_m` apart,
// each found by one IK descent from the previous waypoint (so the arms stay on their branch);
// the last is `to` itself. An Error when a waypoint does not converge within the joint limits,
// or lands on another IK branch than its predecessor (a joint turning more than 0.5 rad, or the
// tools parting by more than 3 mm between them), `to` included: a `to` on another branch than
// the way there cannot be reached so.
Result<std::vector<TwoArmJoints>> straight_two_arm_path(const RobotModel& robot,
                                                        const TwoArmJoints& from,
                                                        const TwoArmJoints& to,
                                                        double step_m = 0.05);

}  // namespace unfurl::robot
